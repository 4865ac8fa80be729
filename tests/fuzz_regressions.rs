//! Every input the fuzz targets (`fuzz/`) found a crash with, replayed: each must now be
//! rejected with a diagnostic or drawn. Add new finds to `tests/fuzz-regressions/<target>/`.

mod fuzz_bodies;

use std::path::Path;

/// Runs `body` on every input kept for `target`.
fn replay(target: &str, body: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-regressions")
        .join(target);
    let mut inputs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    inputs.sort();
    for input in &inputs {
        let data = std::fs::read(input).unwrap();
        if std::panic::catch_unwind(|| body(&data)).is_err() {
            panic!("{} fails again", input.display());
        }
    }
}

#[test]
fn diagram_inputs_found_by_fuzzing_are_handled() {
    replay("diagram", fuzz_bodies::diagram_text);
}

#[test]
fn obj_inputs_found_by_fuzzing_are_handled() {
    replay("obj", fuzz_bodies::obj_text);
}
