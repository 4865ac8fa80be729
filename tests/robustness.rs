//! Mutated diagram files never panic: they are rejected with a diagnostic or render.

use std::path::Path;

const SEED_DIAGRAM: &str = include_str!("../diagrams/flat-gouraud-phong.toml");

/// A small deterministic generator (xorshift), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

const REPLACEMENTS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e30",
    "1e-30",
    "\"\"",
    "[]",
    "{}",
    "[0, 0, 0]",
    "[1e20, 0, 0]",
    "\"#zzz\"",
    "99999999",
    "3.5",
    "\"obj\"",
    "\"teapot\"",
    "true",
    "=",
    "[[",
    "\n",
    "\"",
];

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(3) {
        let at = rng.below(chars.len().max(1));
        match rng.below(3) {
            0 => {
                let end = (at + 1 + rng.below(6)).min(chars.len());
                let with: Vec<char> = REPLACEMENTS[rng.below(REPLACEMENTS.len())]
                    .chars()
                    .collect();
                chars.splice(at..end, with);
            }
            1 => {
                chars.remove(at.min(chars.len().saturating_sub(1)));
            }
            _ => {
                let c = chars[rng.below(chars.len())];
                chars.insert(at, c);
            }
        }
    }
    chars.into_iter().collect()
}

#[test]
fn mutated_diagrams_are_rejected_or_rendered_without_panicking() {
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    let (mut rejected, mut rendered) = (0, 0);
    for _ in 0..600 {
        let text = mutate(&mut rng, SEED_DIAGRAM);
        let path = Path::new("mutant.toml");
        let outcome = std::panic::catch_unwind(|| {
            let diagram = shadelab::diagram::parse(&text, path)?;
            let figure =
                shadelab::diagram::resolve_source(&diagram, &text, path, &shadelab::diagram::Disk)?;
            let list = figure.display_list();
            let scale = 48.0 / figure.size.x.max(figure.size.y);
            Ok::<_, shadelab::diagram::Diagnostic>(
                shadelab::backend::png::render(&list, scale).is_some(),
            )
        });
        match outcome {
            Ok(Ok(true)) => rendered += 1,
            Ok(Ok(false)) => panic!("a resolved figure failed to render:\n{text}"),
            Ok(Err(diagnostic)) => {
                assert!(
                    diagnostic.line > 0,
                    "diagnostics carry a position: {diagnostic}\n{text}"
                );
                rejected += 1;
            }
            Err(_) => panic!("panicked on:\n{text}"),
        }
    }
    assert!(
        rejected > 50 && rendered > 50,
        "both outcomes are exercised: {rejected} rejected, {rendered} rendered"
    );
}
