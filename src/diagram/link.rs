//! Scene links: a diagram document carried in a URL fragment, so that a link opens the
//! explainer on a prepared scene.
//!
//! Two forms:
//! - `#diagram=<name>` names a [bundled](super::bundled) diagram (`#diagram=toon-sphere`).
//! - `#scene=<data>` carries a whole [`Scene`]: the document's text, the name it was opened
//!   under, and the text of the files it refers to that a reader would not have (an OBJ
//!   mesh opened in the browser). `<data>` is URL-safe base64 without padding (RFC 4648
//!   §5, only `A–Z a–z 0–9 - _`, none of which a URL escapes) of a version byte and the
//!   zlib stream of the parts. zlib ends in an Adler-32 checksum, so a link that lost
//!   characters or had some changed is reported as damaged instead of opening a scene
//!   nobody made.
//!
//! Decoding is exact: [`decode`] of [`encode`] gives back the same strings, byte for byte.
//! Nothing in a link is trusted: sizes are limited ([`MAX_SCENE_BYTES`]) before and during
//! decompression, and every failure is a [`LinkError`] that says what is wrong in the
//! reader's terms. This module does no I/O.

use std::fmt;

/// The version byte of the `#scene=` data this module writes.
const VERSION: u8 = 1;
/// Largest decoded scene (document, name and files together), in bytes.
pub const MAX_SCENE_BYTES: usize = 4 * super::MAX_FILE_SIZE;
/// zlib level for links: the best ratio (`miniz_oxide`'s 10); links are small.
const LEVEL: u8 = 10;
/// The URL-safe base64 alphabet.
const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

/// A scene as a link carries it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Scene {
    /// The path the document was opened or saved under (`diagrams/toon-sphere.toml`, or a
    /// bare file name in the browser). Relative OBJ paths start from its folder, and
    /// downloads are named after it. Untrusted: use it as a name, never as a place to write.
    pub name: String,
    /// The diagram document's text.
    pub text: String,
    /// Files the document refers to, under the path the resolver asks for (its folder
    /// joined with the path in the document), with their text.
    pub files: Vec<(String, String)>,
}

/// What a URL fragment asks to open.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Link {
    /// `#diagram=<name>`: a bundled diagram, by its name without `.toml`.
    Bundled(String),
    /// `#scene=<data>`: a scene carried in the link.
    Scene(Scene),
}

/// Why a link cannot be opened.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LinkError {
    /// `#scene=` or `#diagram=` with nothing after it.
    Empty,
    /// A character that URL-safe base64 does not use, at this character index of the data.
    BadCharacter {
        /// Index of the character in the data (0-based).
        index: usize,
        /// The character.
        character: char,
    },
    /// The data stops in the middle (the link was cut short when it was copied).
    Truncated,
    /// The data is complete but wrong (characters changed, or not a shadelab link).
    Damaged,
    /// Written by a newer shadelab (or not by shadelab).
    UnknownVersion(u8),
    /// The scene would be larger than [`MAX_SCENE_BYTES`].
    TooLarge,
    /// A `#diagram=` name that is not a bundled diagram's name.
    UnknownDiagram(String),
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::Empty => write!(f, "the link names no scene (nothing after `=`)"),
            LinkError::BadCharacter { index, character } => write!(
                f,
                "the link's scene data has `{character}` at character {}, which a scene \
                 link never contains",
                index + 1
            ),
            LinkError::Truncated => write!(
                f,
                "the link's scene data stops in the middle; it was probably cut short when \
                 it was copied"
            ),
            LinkError::Damaged => write!(
                f,
                "the link's scene data is damaged (its checksum does not match); some of its \
                 characters were changed"
            ),
            LinkError::UnknownVersion(v) => write!(
                f,
                "the link's scene data has format version {v}; this shadelab reads version \
                 {VERSION}"
            ),
            LinkError::TooLarge => write!(
                f,
                "the link's scene is larger than {} MB",
                MAX_SCENE_BYTES >> 20
            ),
            LinkError::UnknownDiagram(name) => {
                write!(f, "there is no bundled diagram named `{name}`")
            }
        }
    }
}

impl std::error::Error for LinkError {}

/// The `#scene=` data of `scene` (without the `scene=` key).
pub fn encode(scene: &Scene) -> String {
    let mut body = Vec::new();
    let mut part = |bytes: &[u8]| {
        body.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
        body.extend_from_slice(bytes);
    };
    part(scene.name.as_bytes());
    part(scene.text.as_bytes());
    for (path, text) in &scene.files {
        part(path.as_bytes());
        part(text.as_bytes());
    }
    let mut data = vec![VERSION];
    data.extend(miniz_oxide::deflate::compress_to_vec_zlib(&body, LEVEL));
    base64_encode(&data)
}

/// The scene in `#scene=` data (without the `scene=` key).
pub fn decode(data: &str) -> Result<Scene, LinkError> {
    if data.is_empty() {
        return Err(LinkError::Empty);
    }
    // Base64 is 4/3 of the bytes and zlib cannot shrink text below about 1/1000.
    if data.len() / 4 * 3 > MAX_SCENE_BYTES {
        return Err(LinkError::TooLarge);
    }
    let bytes = base64_decode(data)?;
    let (&version, zlib) = bytes.split_first().ok_or(LinkError::Truncated)?;
    if version != VERSION {
        return Err(LinkError::UnknownVersion(version));
    }
    use miniz_oxide::inflate::TINFLStatus;
    let body = miniz_oxide::inflate::decompress_to_vec_zlib_with_limit(zlib, MAX_SCENE_BYTES)
        .map_err(|e| match e.status {
            TINFLStatus::FailedCannotMakeProgress | TINFLStatus::NeedsMoreInput => {
                LinkError::Truncated
            }
            TINFLStatus::HasMoreOutput => LinkError::TooLarge,
            _ => LinkError::Damaged,
        })?;
    let mut parts = Parts { rest: &body };
    let name = parts.next().ok_or(LinkError::Damaged)?;
    let text = parts.next().ok_or(LinkError::Damaged)?;
    let mut files = Vec::new();
    while !parts.rest.is_empty() {
        let path = parts.next().ok_or(LinkError::Damaged)?;
        let contents = parts.next().ok_or(LinkError::Damaged)?;
        files.push((path, contents));
    }
    Ok(Scene { name, text, files })
}

/// The fragment that opens `link`, without the leading `#`.
pub fn fragment(link: &Link) -> String {
    match link {
        Link::Bundled(name) => format!("diagram={name}"),
        Link::Scene(scene) => format!("scene={}", encode(scene)),
    }
}

/// What the URL fragment `fragment` (with or without its leading `#`) asks to open:
/// `None` when it holds neither key (an empty fragment, or an anchor of the page).
/// Keys are separated by `&`; the first `scene` or `diagram` key counts. A `diagram`
/// name is checked by the caller against the bundled list.
pub fn parse_fragment(fragment: &str) -> Result<Option<Link>, LinkError> {
    let fragment = fragment.strip_prefix('#').unwrap_or(fragment);
    for pair in fragment.split('&') {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        match key {
            "scene" => return decode(value).map(|s| Some(Link::Scene(s))),
            "diagram" => {
                let name = percent_decode(value);
                let name = name.strip_suffix(".toml").unwrap_or(&name);
                if name.is_empty() {
                    return Err(LinkError::Empty);
                }
                return Ok(Some(Link::Bundled(name.to_owned())));
            }
            _ => {}
        }
    }
    Ok(None)
}

/// Length-prefixed strings (u32, little-endian) read one after another.
struct Parts<'a> {
    rest: &'a [u8],
}

impl Parts<'_> {
    fn next(&mut self) -> Option<String> {
        let (length, rest) = self.rest.split_first_chunk::<4>()?;
        let length = u32::from_le_bytes(*length) as usize;
        if length > rest.len() {
            return None;
        }
        let (bytes, rest) = rest.split_at(length);
        self.rest = rest;
        String::from_utf8(bytes.to_vec()).ok()
    }
}

fn base64_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for i in 0..=chunk.len() {
            out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
        }
    }
    out
}

fn base64_decode(text: &str) -> Result<Vec<u8>, LinkError> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 2);
    let mut bits = 0u32;
    let mut count = 0;
    for (index, character) in text.chars().enumerate() {
        let value = match character {
            'A'..='Z' => character as u32 - 'A' as u32,
            'a'..='z' => character as u32 - 'a' as u32 + 26,
            '0'..='9' => character as u32 - '0' as u32 + 52,
            '-' => 62,
            '_' => 63,
            _ => return Err(LinkError::BadCharacter { index, character }),
        };
        bits = bits << 6 | value;
        count += 6;
        if count >= 8 {
            count -= 8;
            out.push((bits >> count) as u8);
            bits &= (1 << count) - 1;
        }
    }
    // Two or four bits left over are the zero padding of the last byte; six bits are a
    // character without the byte it started.
    if count == 6 {
        return Err(LinkError::Truncated);
    }
    Ok(out)
}

/// `%XX` escapes decoded (a browser or mail client may escape a name); anything else,
/// including a malformed escape, stays as it is.
fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (
            bytes[i],
            bytes.get(i + 1).and_then(|&b| hex(b)),
            bytes.get(i + 2).and_then(|&b| hex(b)),
        ) {
            (b'%', Some(high), Some(low)) => {
                out.push((high * 16 + low) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene {
            name: "diagrams/toon-sphere.toml".to_owned(),
            text: "title = \"Toon ✓\"\n[canvas]\nwidth = 300\n".to_owned(),
            files: vec![(
                "diagrams/mine.obj".to_owned(),
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_owned(),
            )],
        }
    }

    #[test]
    fn scenes_round_trip_exactly() {
        for scene in [
            scene(),
            Scene::default(),
            Scene {
                files: Vec::new(),
                ..scene()
            },
            Scene {
                text: "x".repeat(100_000),
                ..scene()
            },
        ] {
            let data = encode(&scene);
            assert!(
                data.bytes().all(|b| ALPHABET.contains(&b)),
                "only URL-safe characters: {data}"
            );
            assert_eq!(decode(&data), Ok(scene.clone()));
            let link = Link::Scene(scene);
            assert_eq!(
                parse_fragment(&format!("#{}", fragment(&link))),
                Ok(Some(link))
            );
        }
    }

    #[test]
    fn documents_survive_a_link_unchanged() {
        use crate::diagram::{self, bundled};
        for name in bundled::names() {
            let (path, source) = bundled::diagram(name).unwrap();
            let doc = diagram::parse(source, path.as_ref()).unwrap();
            let text = diagram::to_toml(&doc);
            let scene = Scene {
                name: path.clone(),
                text: text.clone(),
                files: Vec::new(),
            };
            let opened = decode(&encode(&scene)).unwrap();
            let reopened = diagram::parse(&opened.text, opened.name.as_ref()).unwrap();
            assert_eq!(reopened, doc, "{name}");
            assert_eq!(diagram::to_toml(&reopened), text, "{name}");
        }
    }

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        // RFC 4648 §10, in the URL-safe alphabet without padding.
        let vectors = [
            ("", ""),
            ("f", "Zg"),
            ("fo", "Zm8"),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg"),
            ("fooba", "Zm9vYmE"),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, coded) in vectors {
            assert_eq!(base64_encode(plain.as_bytes()), coded);
            assert_eq!(base64_decode(coded).unwrap(), plain.as_bytes());
        }
        assert_eq!(base64_encode(&[0xfb, 0xff, 0xbf]), "-_-_");
        let all: Vec<u8> = (0..=255).collect();
        assert_eq!(base64_decode(&base64_encode(&all)).unwrap(), all);
    }

    #[test]
    fn every_truncation_is_reported_and_never_opens_a_scene() {
        let data = encode(&scene());
        for end in 0..data.len() {
            let error = decode(&data[..end]).expect_err("a cut link must not decode");
            let expected = if end == 0 {
                LinkError::Empty
            } else {
                LinkError::Truncated
            };
            assert_eq!(
                error,
                expected,
                "cut after {end} of {} characters",
                data.len()
            );
        }
    }

    #[test]
    fn changed_characters_are_reported_as_damage() {
        let data = encode(&scene());
        let mut opened = 0;
        for i in 2..data.len() {
            let mut bytes = data.clone().into_bytes();
            bytes[i] = if bytes[i] == b'A' { b'B' } else { b'A' };
            let changed = String::from_utf8(bytes).unwrap();
            match decode(&changed) {
                Ok(s) => {
                    // Only the zero padding bits of the last character may change freely.
                    assert_eq!(s, scene(), "character {i} changed the scene silently");
                    opened += 1;
                }
                Err(e) => assert!(
                    matches!(e, LinkError::Damaged | LinkError::Truncated),
                    "character {i}: {e:?}"
                ),
            }
        }
        assert!(opened <= 1);
    }

    #[test]
    fn malformed_data_says_what_is_wrong() {
        assert_eq!(decode(""), Err(LinkError::Empty));
        assert_eq!(
            decode("AQ+x"),
            Err(LinkError::BadCharacter {
                index: 2,
                character: '+'
            })
        );
        assert_eq!(decode("Ag"), Err(LinkError::UnknownVersion(2)));
        assert_eq!(
            decode(&base64_encode(&[VERSION, 1, 2, 3, 4])),
            Err(LinkError::Damaged)
        );
        // A valid zlib stream whose parts do not add up.
        let mut short = vec![VERSION];
        short.extend(miniz_oxide::deflate::compress_to_vec_zlib(
            &[9, 0, 0, 0, b'a'],
            6,
        ));
        assert_eq!(decode(&base64_encode(&short)), Err(LinkError::Damaged));
        // Invalid UTF-8 in a part.
        let mut latin1 = vec![VERSION];
        latin1.extend(miniz_oxide::deflate::compress_to_vec_zlib(
            &[1, 0, 0, 0, 0xe9, 0, 0, 0, 0],
            6,
        ));
        assert_eq!(decode(&base64_encode(&latin1)), Err(LinkError::Damaged));
        for error in [
            LinkError::Truncated,
            LinkError::Damaged,
            LinkError::TooLarge,
        ] {
            assert!(error.to_string().starts_with("the link's scene"));
        }
    }

    #[test]
    fn decompression_bombs_stop_at_the_limit() {
        let mut bomb = vec![VERSION];
        let zeros = vec![0u8; MAX_SCENE_BYTES + 1];
        bomb.extend(miniz_oxide::deflate::compress_to_vec_zlib(&zeros, 10));
        let data = base64_encode(&bomb);
        assert!(data.len() < 100_000, "{}", data.len());
        assert_eq!(decode(&data), Err(LinkError::TooLarge));
        assert_eq!(
            decode(&"A".repeat(MAX_SCENE_BYTES * 2)),
            Err(LinkError::TooLarge)
        );
    }

    #[test]
    fn fragments_name_bundled_diagrams_or_nothing() {
        let bundled = |name: &str| Ok(Some(Link::Bundled(name.to_owned())));
        assert_eq!(
            parse_fragment("#diagram=toon-sphere"),
            bundled("toon-sphere")
        );
        assert_eq!(
            parse_fragment("diagram=toon-sphere.toml"),
            bundled("toon-sphere")
        );
        assert_eq!(
            parse_fragment("#x=1&diagram=toon%2Dsphere"),
            bundled("toon-sphere")
        );
        assert_eq!(parse_fragment("#diagram="), Err(LinkError::Empty));
        assert_eq!(parse_fragment("#scene="), Err(LinkError::Empty));
        assert_eq!(parse_fragment("#scene"), Err(LinkError::Empty));
        assert_eq!(parse_fragment(""), Ok(None));
        assert_eq!(parse_fragment("#"), Ok(None));
        assert_eq!(parse_fragment("#gallery"), Ok(None));
        assert_eq!(percent_decode("a%2"), "a%2");
        assert_eq!(percent_decode("%E2%9C%93%zz"), "✓%zz");
        assert_eq!(
            fragment(&Link::Bundled("toon-sphere".to_owned())),
            "diagram=toon-sphere"
        );
    }
}
