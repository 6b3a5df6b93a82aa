//! The real logs of ../shared/fixtures-external that the log tests read,
//! found on disk, so that a log added there cannot be missed by a test that
//! pins every log's counts. Only lists files; reads none.

/// The shared fixtures folder, with its trailing slash.
pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures-external/");

/// Every log as `folder/file`, sorted: `.log` and `.nmea` files and the
/// OpenCPN TXT excerpt (the other `.txt`, `.chk` and `.tsv` files are
/// decoded values, code lists and vectors, not logs).
pub fn list() -> Vec<String> {
    let mut on_disk = Vec::new();
    for dir in std::fs::read_dir(SHARED).expect("shared fixtures beside the repository") {
        let dir = dir.expect("entry").path();
        if !dir.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&dir).expect("folder") {
            let p = f.expect("entry").path();
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            if name.ends_with(".log") || name.ends_with(".nmea") || name == "Hakefjord-TXT-lines.txt" {
                let folder = dir.file_name().and_then(|n| n.to_str()).unwrap_or_default();
                on_disk.push(format!("{folder}/{name}"));
            }
        }
    }
    on_disk.sort();
    on_disk
}
