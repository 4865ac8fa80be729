//! What the fuzz targets (`fuzz/`) run on each input, shared with the regression test
//! (`tests/fuzz_regressions.rs`) that replays every input they found.
//!
//! Each body panics (so libFuzzer reports a crash) when the library breaks a promise:
//! it panics itself, a resolved sheet fails to draw, a diagnostic has no position, or a
//! saved document does not read back.

use std::path::{Path, PathBuf};

use shadelab::diagram::{self, FileSource};

/// The OBJ file every `obj = "…"` path of a fuzzed diagram reads: a small valid mesh.
const TETRAHEDRON: &str =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

/// Serves the tetrahedron for `*.obj` and nothing else.
struct Tetrahedron;

impl FileSource for Tetrahedron {
    fn read(&self, path: &Path) -> Result<String, String> {
        if path.extension().is_some_and(|e| e == "obj") {
            Ok(TETRAHEDRON.to_owned())
        } else {
            Err("no such file".to_owned())
        }
    }
}

/// Diagram text → parse → resolve (with panels and sweeps) → warnings → display list →
/// PNG at most 64 pixels wide, plus the app's save-and-reload round trip.
pub fn diagram_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = PathBuf::from("fuzz.toml");
    let doc = match diagram::parse(text, &path) {
        Ok(doc) => doc,
        Err(e) => {
            assert!(e.line > 0, "a parse error without a position: {e}");
            return;
        }
    };
    let saved = diagram::to_toml(&doc);
    let reread = diagram::parse(&saved, &path)
        .unwrap_or_else(|e| panic!("a saved document does not read back: {e}\n{saved}"));
    assert_eq!(diagram::to_toml(&reread), saved, "saving is not stable");
    let sheet = match diagram::resolve_sheet(&doc, text, &path, &Tetrahedron) {
        Ok(sheet) => sheet,
        Err(e) => {
            assert!(e.line > 0, "a resolve error without a position: {e}");
            return;
        }
    };
    for warning in diagram::lint(&doc, &sheet, text, &path) {
        assert!(warning.line > 0, "a warning without a position: {warning}");
    }
    let list = sheet.display_list();
    // At most 64 pixels on the long side, at least 1 on the short one.
    let scale = (64.0 / sheet.size.x.max(sheet.size.y)).max(1.0 / sheet.size.x.min(sheet.size.y));
    assert!(
        shadelab::backend::png::render(&list, scale).is_some(),
        "a resolved sheet of {} × {} does not draw at scale {scale}",
        sheet.size.x,
        sheet.size.y
    );
}

/// OBJ text → mesh, with both normal weightings; a loaded mesh is valid.
pub fn obj_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for weighting in [
        shadelab::geometry::NormalWeighting::Area,
        shadelab::geometry::NormalWeighting::Angle,
    ] {
        match shadelab::obj::parse_obj(text, weighting) {
            Ok(mut mesh) => {
                mesh.validate()
                    .unwrap_or_else(|e| panic!("parse_obj returned an invalid mesh: {e}"));
                assert!(mesh.normals.iter().all(|n| n.is_normalized()));
            }
            Err(e) => {
                let lines = text.lines().count().max(1);
                assert!(
                    (1..=lines).contains(&e.line) && e.column > 0,
                    "position {}:{} outside the file of {lines} lines: {e}",
                    e.line,
                    e.column
                );
            }
        }
    }
}
