/* Test-only stand-in for bcryptprimitives.dll, which Wine 8.0 lacks and Rust's std imports
 * (ProcessPrng, since Rust 1.78) for HashMap seeds. Placed next to the host under wine only;
 * real Windows 10 and later ships the DLL. Random bytes from RtlGenRandom, as Windows 7 had. */
#include <windows.h>

BOOLEAN NTAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
