//! Wavefront OBJ files as meshes: checked line by line for exact error positions, loaded
//! with `tobj`, polygons triangulated in their own plane.
//!
//! Only geometry is read: `v`, `vt` (checked, then unused), `vn` and `f`, with objects and
//! groups merged into one mesh. Line (`l`) and point (`p`) elements are skipped, and
//! material libraries are not opened. The caller reads the file and prefixes its path to
//! the `line:column` of an [`ObjError`].

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use crate::geometry::{Mesh, NormalWeighting, face_normal, vertex_normals};

/// Files with more triangles than this (after triangulating polygons) are rejected.
pub const MAX_TRIANGLES: usize = 5_000_000;

/// Files with more vertex, normal or texture-coordinate lines than this are rejected.
pub const MAX_VERTICES: usize = 10_000_000;

/// Why an OBJ file could not be loaded, and where (1-based line and column, in characters).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjError {
    /// Line of the problem, from 1.
    pub line: usize,
    /// Column of the problem within its line, from 1, counted in characters.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for ObjError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for ObjError {}

/// Parses OBJ text into one mesh.
///
/// Faces with more than three vertices are projected onto their own plane (Newell normal)
/// and triangulated there, keeping their winding; each stays one face for flat shading.
/// The file's normals are used when its faces give them; otherwise every vertex gets the
/// average of the normals of the faces around it, weighted by face area or by the face's
/// corner angle. For that average, vertices at exactly the same position count as one, so
/// neither groups nor texture seams show as creases.
///
/// Errors (never panics) on malformed or non-finite numbers, indices out of range, faces
/// with fewer than three vertices, zero-length normals, faces that mix corners with and
/// without normals, self-intersecting or zero-area polygons, files without faces and
/// files beyond [`MAX_TRIANGLES`] or [`MAX_VERTICES`].
pub fn parse_obj(source: &str, weighting: NormalWeighting) -> Result<Mesh, ObjError> {
    let scan = Scan::run(source)?;
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj_buf(&mut scan.cleaned.as_bytes(), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| ObjError {
        line: scan.lines,
        column: 1,
        message: format!("the OBJ loader failed: {e}"),
    })?;

    let mut mesh = Mesh::default();
    let mut face = 0;
    for model in &models {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        let normals: Vec<Vec3> = m.normals.chunks_exact(3).map(Vec3::from_slice).collect();
        for (k, p) in m.positions.chunks_exact(3).enumerate() {
            let normal = normals.get(k).copied().unwrap_or(Vec3::ZERO);
            mesh.push_vertex(Vec3::from_slice(p), normal);
        }
        let triangles = m.indices.len() / 3;
        let arities: Vec<usize> = if m.face_arities.is_empty() {
            vec![3; triangles]
        } else {
            m.face_arities.iter().map(|&a| a as usize).collect()
        };
        let mut offset = 0;
        for arity in arities {
            let Some(corners) = m.indices.get(offset..offset + arity) else {
                break;
            };
            offset += arity;
            let points: Vec<Vec3> = corners
                .iter()
                .map(|&i| mesh.positions[(base + i) as usize])
                .collect();
            let triangles = triangulate(&points);
            let face_index = u32::try_from(face).unwrap_or(u32::MAX);
            if triangles.is_empty() {
                let (line, column) = scan.faces.get(face).copied().unwrap_or((scan.lines, 1));
                return Err(ObjError {
                    line,
                    column,
                    message: "the polygon has no area or crosses itself".into(),
                });
            }
            for t in triangles {
                mesh.push_triangle(t.map(|k| base + corners[k]), face_index);
            }
            face += 1;
        }
    }
    if !scan.has_normals {
        mesh.normals = computed_normals(&mesh, weighting);
    }
    mesh.validate().map_err(|e| ObjError {
        line: 1,
        column: 1,
        message: e.to_string(),
    })?;
    Ok(mesh)
}

/// Triangles of the polygon `points` (indices into it), counter-clockwise about its
/// normal as the polygon is.
fn triangulate(points: &[Vec3]) -> Vec<[usize; 3]> {
    if points.len() == 3 {
        return vec![[0, 1, 2]];
    }
    let Some(normal) = face_normal(points) else {
        return Vec::new();
    };
    // (u, v, normal) is right-handed, so the winding about the normal is kept in 2D.
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let projected: Vec<Vec2> = points
        .iter()
        .map(|&p| {
            let d = p - points[0];
            Vec2::new(d.dot(u), d.dot(v))
        })
        .collect();
    crate::triangulate::triangulate_polygon(&projected)
}

/// Vertex normals averaged over the faces around each vertex, with vertices at the same
/// position welded. Area weighting adds each face's whole area vector (the sum of its
/// triangles' cross products) once to each of its vertices, so it does not depend on
/// how a polygon was split; angle weighting sums the triangles' corner angles, which add
/// up to the polygon's.
fn computed_normals(mesh: &Mesh, weighting: NormalWeighting) -> Vec<Vec3> {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut welded_positions = Vec::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            // Adding 0.0 turns −0.0 into +0.0, so the two weld.
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            *ids.entry(key).or_insert_with(|| {
                welded_positions.push(*p);
                (welded_positions.len() - 1) as u32
            })
        })
        .collect();
    let triangles: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| welded[i as usize]))
        .collect();
    let fallback = Vec3::Y;
    let per_welded = match weighting {
        NormalWeighting::Angle => {
            vertex_normals(&welded_positions, &triangles, weighting, fallback)
        }
        NormalWeighting::Area => {
            let faces = mesh.face_count() as usize;
            let mut area = vec![Vec3::ZERO; faces];
            let mut corners: Vec<(u32, u32)> = Vec::new();
            for (t, &f) in triangles.iter().zip(&mesh.triangle_faces) {
                let [a, b, c] = t.map(|i| welded_positions[i as usize]);
                area[f as usize] += (b - a).cross(c - a);
                corners.extend(t.iter().map(|&i| (f, i)));
            }
            corners.sort_unstable();
            corners.dedup();
            let mut sums = vec![Vec3::ZERO; welded_positions.len()];
            for (f, i) in corners {
                sums[i as usize] += area[f as usize];
            }
            sums.into_iter()
                .map(|s| s.try_normalize().unwrap_or(fallback))
                .collect()
        }
    };
    welded.iter().map(|&i| per_welded[i as usize]).collect()
}

/// The line-by-line check, and the text handed to tobj.
struct Scan {
    /// The source with comments removed and skipped elements blanked, line for line.
    cleaned: String,
    /// Number of lines of the source.
    lines: usize,
    /// Where each face (`f` line) starts, in file order.
    faces: Vec<(usize, usize)>,
    /// Whether the faces' corners carry normals (all of them do, or none).
    has_normals: bool,
}

/// A whitespace-separated word and its 1-based column.
#[derive(Clone, Copy)]
struct Word<'a> {
    text: &'a str,
    column: usize,
}

impl Scan {
    fn run(source: &str) -> Result<Self, ObjError> {
        let mut scan = Scan {
            cleaned: String::with_capacity(source.len()),
            lines: 0,
            faces: Vec::new(),
            has_normals: false,
        };
        let mut counts = Counts::default();
        let mut normals_seen: Option<bool> = None;
        let mut colours_seen: Option<bool> = None;
        let mut triangles = 0usize;
        // One list of words for all lines, so that a line allocates nothing.
        let mut words = Vec::new();
        for (index, raw) in source.lines().enumerate() {
            let line = index + 1;
            scan.lines = line;
            let content = raw.split('#').next().unwrap_or("");
            split_words(content, &mut words);
            let err = |column: usize, message: String| ObjError {
                line,
                column,
                message,
            };
            let Some(&keyword) = words.first() else {
                scan.cleaned.push('\n');
                continue;
            };
            let args = &words[1..];
            // The column after the line's last character, counted only for an error there.
            let end = || content.chars().count() + 1;
            match keyword.text {
                "v" => {
                    if !matches!(args.len(), 3 | 4 | 6) {
                        let column = args.get(3).map_or_else(end, |w| w.column);
                        return Err(err(
                            column,
                            format!(
                                "a vertex has 3 coordinates, optionally w or an RGB colour; \
                                 found {} numbers",
                                args.len()
                            ),
                        ));
                    }
                    let values = numbers(args, line)?;
                    if args.len() == 4 {
                        let w = values[3];
                        if w == 0.0 {
                            return Err(err(args[3].column, "w must not be zero".into()));
                        }
                        if values[..3].iter().any(|x| !(x / w).is_finite()) {
                            return Err(err(
                                args[3].column,
                                "dividing by w leaves a non-finite coordinate".into(),
                            ));
                        }
                    }
                    let coloured = args.len() == 6;
                    if *colours_seen.get_or_insert(coloured) != coloured {
                        return Err(err(
                            keyword.column,
                            "some vertices have colours and others do not".into(),
                        ));
                    }
                    counts.add(Kind::Position, keyword.column, line)?;
                }
                "vn" => {
                    if args.len() != 3 {
                        let column = args.get(3).map_or_else(end, |w| w.column);
                        return Err(err(
                            column,
                            format!("a normal has 3 coordinates; found {}", args.len()),
                        ));
                    }
                    let values = numbers(args, line)?;
                    if Vec3::new(values[0], values[1], values[2])
                        .try_normalize()
                        .is_none()
                    {
                        return Err(err(keyword.column, "the normal has zero length".into()));
                    }
                    counts.add(Kind::Normal, keyword.column, line)?;
                }
                "vt" => {
                    if !matches!(args.len(), 2 | 3) {
                        let column = args.get(3).map_or_else(end, |w| w.column);
                        return Err(err(
                            column,
                            format!(
                                "a texture coordinate has 2 or 3 numbers; found {}",
                                args.len()
                            ),
                        ));
                    }
                    numbers(args, line)?;
                    counts.add(Kind::Texture, keyword.column, line)?;
                }
                "f" => {
                    if args.len() < 3 {
                        return Err(err(
                            keyword.column,
                            format!(
                                "a face needs at least 3 vertices; this one has {}",
                                args.len()
                            ),
                        ));
                    }
                    for &corner in args {
                        let has_normal = check_corner(corner, &counts, line)?;
                        if *normals_seen.get_or_insert(has_normal) != has_normal {
                            return Err(err(
                                corner.column,
                                "some face vertices have normals and others do not".into(),
                            ));
                        }
                    }
                    triangles += args.len() - 2;
                    if triangles > MAX_TRIANGLES {
                        return Err(err(
                            keyword.column,
                            format!("the mesh has more than {MAX_TRIANGLES} triangles"),
                        ));
                    }
                    scan.faces.push((line, keyword.column));
                }
                "usemtl" if args.is_empty() => {
                    return Err(err(end(), "`usemtl` needs a material name".into()));
                }
                "l" | "p" => {
                    scan.cleaned.push('\n');
                    continue;
                }
                _ => {}
            }
            scan.cleaned.push_str(content);
            scan.cleaned.push('\n');
        }
        if scan.faces.is_empty() {
            return Err(ObjError {
                line: scan.lines.max(1),
                column: 1,
                message: "the file has no faces".into(),
            });
        }
        scan.has_normals = normals_seen == Some(true);
        Ok(scan)
    }
}

/// The words of `line` with their columns, into `words` (emptied first).
fn split_words<'a>(line: &'a str, words: &mut Vec<Word<'a>>) {
    words.clear();
    let mut start: Option<(usize, usize)> = None;
    for (column, (byte, c)) in line.char_indices().enumerate() {
        match (c.is_whitespace(), start) {
            (false, None) => start = Some((byte, column + 1)),
            (true, Some((from, col))) => {
                words.push(Word {
                    text: &line[from..byte],
                    column: col,
                });
                start = None;
            }
            _ => {}
        }
    }
    if let Some((from, column)) = start {
        words.push(Word {
            text: &line[from..],
            column,
        });
    }
}

/// Parses every word as a finite number (as tobj will, in f32): the values of the first
/// six words (elements have at most six numbers; the callers check how many).
fn numbers(words: &[Word], line: usize) -> Result<[f32; 6], ObjError> {
    let mut values = [0.0; 6];
    for (value, w) in values.iter_mut().zip(words) {
        *value = match w.text.parse::<f32>() {
            Ok(x) if x.is_finite() => x,
            Ok(_) => {
                return Err(ObjError {
                    line,
                    column: w.column,
                    message: format!("`{}` is not a finite number", w.text),
                });
            }
            Err(_) => {
                return Err(ObjError {
                    line,
                    column: w.column,
                    message: format!("`{}` is not a number", w.text),
                });
            }
        };
    }
    Ok(values)
}

/// What a face corner's indices refer to.
#[derive(Clone, Copy)]
enum Kind {
    Position,
    Texture,
    Normal,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Position => "vertex",
            Kind::Texture => "texture coordinate",
            Kind::Normal => "normal",
        }
    }

    fn plural(self) -> &'static str {
        match self {
            Kind::Position => "vertices",
            Kind::Texture => "texture coordinates",
            Kind::Normal => "normals",
        }
    }

    /// `1 vertex`, `3 vertices`.
    fn count(self, n: usize) -> String {
        format!("{n} {}", if n == 1 { self.name() } else { self.plural() })
    }
}

/// How many of each element have been defined so far.
#[derive(Default)]
struct Counts([usize; 3]);

impl Counts {
    fn get(&self, kind: Kind) -> usize {
        self.0[kind as usize]
    }

    fn add(&mut self, kind: Kind, column: usize, line: usize) -> Result<(), ObjError> {
        let count = &mut self.0[kind as usize];
        *count += 1;
        if *count > MAX_VERTICES {
            return Err(ObjError {
                line,
                column,
                message: format!("the file has more than {MAX_VERTICES} {}", kind.plural()),
            });
        }
        Ok(())
    }
}

/// Checks one face corner (`v`, `v/vt`, `v//vn` or `v/vt/vn`) against the elements
/// defined so far; returns whether it has a normal.
fn check_corner(corner: Word, counts: &Counts, line: usize) -> Result<bool, ObjError> {
    let kinds = [Kind::Position, Kind::Texture, Kind::Normal];
    let err = |column: usize, message: String| ObjError {
        line,
        column,
        message,
    };
    if corner.text.bytes().filter(|&b| b == b'/').count() > 2 {
        return Err(err(
            corner.column,
            format!(
                "`{}` is not a face vertex (v, v/vt, v//vn or v/vt/vn)",
                corner.text
            ),
        ));
    }
    let mut column = corner.column;
    let mut has_normal = false;
    for (k, part) in corner.text.split('/').enumerate() {
        let kind = kinds[k];
        if part.is_empty() {
            if k == 0 {
                return Err(err(column, "a face vertex needs a vertex index".into()));
            }
        } else {
            let index: i64 = part
                .parse()
                .map_err(|_| err(column, format!("`{part}` is not an index")))?;
            let count = counts.get(kind) as i64;
            if index == 0 {
                return Err(err(column, "OBJ indices start at 1; 0 is not valid".into()));
            }
            if index > count || index < -count {
                return Err(err(
                    column,
                    format!(
                        "{} index {index} is out of range: only {} {} defined so far",
                        kind.name(),
                        kind.count(count as usize),
                        if count == 1 { "is" } else { "are" }
                    ),
                ));
            }
        }
        has_normal = k == 2 && !part.is_empty();
        column += part.chars().count() + 1;
    }
    Ok(has_normal)
}

/// Writes a mesh as OBJ text with positions, normals and one `f` line per triangle
/// (`v//vn` corners), 6 significant decimals: the inverse of [`parse_obj`] up to rounding.
pub fn write_obj(mesh: &Mesh, comment: &str) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for line in comment.lines() {
        let _ = writeln!(out, "# {line}");
    }
    for p in &mesh.positions {
        let _ = writeln!(out, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z);
    }
    for n in &mesh.normals {
        let _ = writeln!(out, "vn {:.6} {:.6} {:.6}", n.x, n.y, n.z);
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        let _ = writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(source: &str) -> ObjError {
        parse_obj(source, NormalWeighting::Area).expect_err("should be rejected")
    }

    fn at(source: &str) -> (usize, usize) {
        let e = error(source);
        (e.line, e.column)
    }

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn error_positions() {
        assert_eq!(at("v 0 0 0\nv 1 x 0\n"), (2, 5));
        assert_eq!(
            error("v 0 0 0\nv 1 x 0\n").to_string(),
            "2:5: `x` is not a number"
        );
        assert_eq!(at("v 0 0 0\nv  1 NaN 0\n"), (2, 6));
        assert_eq!(at("v inf 0 0\n"), (1, 3));
        assert_eq!(at("v 1e39 0 0\n"), (1, 3));
        assert_eq!(at(&format!("{SQUARE}f 1 2 5\n")), (5, 7));
        assert_eq!(at(&format!("{SQUARE}f 1 2 -5\n")), (5, 7));
        assert_eq!(at(&format!("{SQUARE}f 1 0 3\n")), (5, 5));
        assert_eq!(at(&format!("{SQUARE}  f 1 2\n")), (5, 3));
        assert_eq!(at(&format!("{SQUARE}vn 0 0 0\nf 1//1 2//1 3//1\n")), (5, 1));
        assert_eq!(
            at(&format!("{SQUARE}vn 0 0 1\nf 1//1 2//2 3//1\n")),
            (6, 11)
        );
        assert_eq!(at(&format!("{SQUARE}vt 0 0\nf 1/1 2/x 3/1\n")), (6, 9));
        assert_eq!(at(&format!("{SQUARE}vn 0 0 1\nf 1//1 2 3//1\n")), (6, 8));
        assert_eq!(at("v 0 0\n"), (1, 6));
        assert_eq!(at("v 0 0 0 0\n"), (1, 9));
        assert_eq!(at(SQUARE), (4, 1));
        assert_eq!(at(""), (1, 1));
        // Columns count characters, not bytes.
        assert_eq!(at("g é\nv 0 0 0\nv\u{3000}1\u{3000}y 0"), (3, 5));
    }

    #[test]
    fn comments_and_skipped_elements() {
        let source = format!("# a square\n{SQUARE}l 1 2\np 3\nf 1 2 3 4 # the face\n");
        let mesh = parse_obj(&source, NormalWeighting::Area).unwrap();
        assert_eq!(mesh.triangles.len(), 2);
        assert_eq!(mesh.face_count(), 1);
    }

    #[test]
    fn relative_indices_and_objects_merge() {
        let source = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n\
                      o b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n";
        let mesh = parse_obj(source, NormalWeighting::Area).unwrap();
        assert_eq!(mesh.triangles.len(), 2);
        assert_eq!(mesh.face_count(), 2);
        assert_eq!(mesh.positions.len(), 6);
    }

    #[test]
    fn file_normals_are_used() {
        let source = format!("{SQUARE}vn 0 0 2\nvn 0 1 1\nf 1//1 2//1 3//2 4//1\n");
        let mesh = parse_obj(&source, NormalWeighting::Area).unwrap();
        let tilted = Vec3::new(0.0, 1.0, 1.0).normalize();
        assert!(mesh.normals.iter().any(|n| n.distance(tilted) < 1e-6));
        assert!(mesh.normals.iter().filter(|&&n| n == Vec3::Z).count() == 3);
    }

    #[test]
    fn self_intersecting_polygons_are_errors() {
        // A bow tie.
        let source = "v 0 0 0\nv 1 1 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 4\n";
        assert_eq!(at(source), (5, 1));
    }

    #[test]
    fn odd_polygons_load_or_fail_without_panicking() {
        let polygons = [
            "f 1 2 3 1",
            "f 1 2 2 3",
            "f 1 1 1 1",
            "f 1 2 5 3",
            "f 1 5 2 6",
            "f 1 2 3 4 5 6 7 8",
            "f 7 8 7 8",
            "f 1 2 3 4 1 2 3 4",
        ];
        let vertices = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0 0\nv 2 0 0\n\
                        v 1e30 1e30 0\nv -1e30 1e30 1e30\n";
        for polygon in polygons {
            let source = format!("{vertices}{polygon}\n");
            for weighting in [NormalWeighting::Area, NormalWeighting::Angle] {
                match parse_obj(&source, weighting) {
                    Ok(mesh) => assert!(mesh.normals.iter().all(|n| n.is_normalized())),
                    Err(e) => assert_eq!((e.line, e.column), (9, 1), "{polygon}: {e}"),
                }
            }
        }
    }

    #[test]
    fn too_many_triangles_is_an_error() {
        let fan: String = std::iter::once("f")
            .chain(std::iter::repeat_n("1", MAX_TRIANGLES + 3))
            .collect::<Vec<_>>()
            .join(" ");
        let e = error(&format!("{SQUARE}{fan}\n"));
        assert_eq!((e.line, e.column), (5, 1));
        assert!(e.message.contains("more than 5000000 triangles"));
    }

    #[test]
    fn written_meshes_read_back() {
        let teapot = crate::geometry::teapot(3);
        let text = write_obj(&teapot, "teapot\nsecond line");
        assert!(text.starts_with("# teapot\n# second line\n"));
        let back = parse_obj(&text, NormalWeighting::Area).expect("valid OBJ");
        assert_eq!(back.triangles.len(), teapot.triangles.len());
        let area = |m: &Mesh| -> f32 {
            m.triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| m.positions[i as usize]);
                    (b - a).cross(c - a).length() * 0.5
                })
                .sum()
        };
        assert!((area(&back) - area(&teapot)).abs() < 1e-3 * area(&teapot));
    }
}
