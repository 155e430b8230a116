//! Any bytes given as a checkpoint must load or be refused with an error:
//! never a panic or an allocation the file does not pay for. What loads must
//! save again to a file that loads to the same rows, bit for bit.
#![no_main]

use libfuzzer_sys::fuzz_target;
use strahl::checkpoint::Checkpoint;

fn saved(dir: &std::path::Path, name: &str, c: &Checkpoint) -> Vec<u8> {
    let path = dir.join(name);
    Checkpoint::save(
        &path,
        c.fingerprint,
        (c.width, c.height),
        c.window,
        c.aovs,
        c.rows.iter().map(|(y, r)| (*y, r)),
    )
    .expect("a loaded checkpoint saves");
    std::fs::read(&path).expect("and reads back")
}

fuzz_target!(|data: &[u8]| {
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    let path = dir.path().join("fuzz.ckpt");
    if std::fs::write(&path, data).is_err() {
        return;
    }
    let Ok(loaded) = Checkpoint::load(&path) else {
        return;
    };
    let once = saved(dir.path(), "once.ckpt", &loaded);
    let again = Checkpoint::load(&dir.path().join("once.ckpt")).expect("a saved checkpoint loads");
    assert_eq!(once, saved(dir.path(), "twice.ckpt", &again));
});
