/* A host logger as FMI tools write it: printf-style, formatting the message with its
 * arguments, then handing the finished text to the Rust side. */
#include <stdarg.h>
#include <stdio.h>

void harness_record(void *environment, const char *instance, int status, const char *category,
                    const char *message);

void harness_logger(void *environment, const char *instance, int status, const char *category,
                    const char *message, ...) {
    char buffer[16384];
    va_list args;
    va_start(args, message);
    vsnprintf(buffer, sizeof buffer, message ? message : "(null)", args);
    va_end(args);
    harness_record(environment, instance ? instance : "(null)", status,
                   category ? category : "(null)", buffer);
}

void harness_reenter(void *environment);

/* A logger that misbehaves: it records the message, then calls back into the instance it
 * logs for (what it calls is chosen on the Rust side, `harness_reenter`). */
void harness_reentrant_logger(void *environment, const char *instance, int status,
                              const char *category, const char *message, ...) {
    char buffer[16384];
    va_list args;
    va_start(args, message);
    vsnprintf(buffer, sizeof buffer, message ? message : "(null)", args);
    va_end(args);
    harness_record(environment, instance ? instance : "(null)", status,
                   category ? category : "(null)", buffer);
    harness_reenter(environment);
}
