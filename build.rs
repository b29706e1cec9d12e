fn main() {
    println!("cargo:rustc-env=WMR_GUID={{00000000-0000-0000-0000-000000000000}}");
    let out = std::env::var("OUT_DIR").unwrap();
    std::fs::write(format!("{out}/modelDescription.xml"), "").unwrap();
}
