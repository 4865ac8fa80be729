//! Words for messages: numbers as a person writes them, "did you mean" by edit distance,
//! lists and plurals, and serde's messages said in the file's terms.

use super::schema::{Shape, schema};

/// A number as a person writes it: the shortest decimal that reads back as `v`
/// (`0.1`, `600`, `1e-9`), never `90.000000001` or `600.0`.
pub fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".to_owned()
        } else if v > 0.0 {
            "inf".to_owned()
        } else {
            "-inf".to_owned()
        };
    }
    let magnitude = v.abs();
    if (1e-5..1e15).contains(&magnitude) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// [`number`] for a value computed in `f32`: its shortest `f32` decimal.
pub fn number32(v: f32) -> String {
    number(format!("{v}").parse().unwrap_or(f64::from(v)))
}

/// `a`, `a or b`, `a, b or c`.
pub fn or_list(items: &[String]) -> String {
    join(items, "or")
}

/// `a`, `a and b`, `a, b and c`.
pub fn and_list(items: &[String]) -> String {
    join(items, "and")
}

fn join(items: &[String], word: &str) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} {word} {last}", rest.join(", ")),
    }
}

/// `1 object`, `3 objects`.
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The candidate closest to `word` by edit distance, if it is close enough to be a typo
/// (at most a third of the word's letters, and at least one, differ).
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let lower = word.to_lowercase();
    let limit = (lower.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .filter(|c| *c != word)
        .map(|c| (edit_distance(&lower, &c.to_lowercase()), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Levenshtein distance with adjacent transpositions counted as one edit.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut rows = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in rows.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in rows[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (rows[i - 1][j] + 1)
                .min(rows[i][j - 1] + 1)
                .min(rows[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(rows[i - 2][j - 2] + 1);
            }
            rows[i][j] = d;
        }
    }
    rows[a.len()][b.len()]
}

/// `did you mean `x`?` for `word` among `candidates`.
pub fn suggestion<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    did_you_mean(word, candidates).map(|c| format!("did you mean `{c}`?"))
}

/// A serde or TOML parser message, rewritten for a person: the message, and help.
/// `path` is the schema path of the value the parser stopped at: the schema knows what
/// it takes.
pub fn parse_message(message: &str, path: &str) -> (String, Option<String>) {
    let message = message.trim_end();
    let described = schema().describe(path);
    // A misspelt name that opens a table (`mesh = { shpere = … }`) is a key of its own;
    // the names it should be are those of the table's key.
    let parent = path.rsplit_once('.').map_or("", |(p, _)| p);
    let described_or_parent = || described.clone().or_else(|| schema().describe(parent));
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (word, expected) = split_expected(rest);
        let names = quoted_names(expected);
        return (
            format!("unknown key `{word}`"),
            Some(
                suggestion(word, names.iter().map(String::as_str))
                    .unwrap_or_else(|| format!("the keys here are {}", backticked(&names))),
            ),
        );
    }
    if let Some(rest) = message.strip_prefix("unexpected keys in table: ") {
        let (words, available) = rest.split_once(", available keys: ").unwrap_or((rest, ""));
        let names: Vec<String> = available.split(", ").map(str::to_owned).collect();
        let word = words.split(", ").next().unwrap_or(words);
        return (
            format!("unknown key `{word}`"),
            Some(
                suggestion(word, names.iter().map(String::as_str))
                    .unwrap_or_else(|| format!("the keys here are {}", backticked(&names))),
            ),
        );
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let (word, expected) = split_expected(rest);
        let names = quoted_names(expected);
        let help = suggestion(word, names.iter().map(String::as_str));
        let takes = described_or_parent().unwrap_or_else(|| or_list(&names));
        return (format!("`{word}` is not known here; use {takes}"), help);
    }
    if let Some(field) = message
        .strip_prefix("missing field `")
        .and_then(|r| r.strip_suffix('`'))
    {
        let child = if path.is_empty() {
            field.to_owned()
        } else {
            format!("{path}.{field}")
        };
        let what = schema()
            .describe(&child)
            .map_or(String::new(), |d| format!(", {d}"));
        return (format!("missing `{field}`{what}"), None);
    }
    if let Some(rest) = message.strip_prefix("invalid type: ") {
        let (found, _) = rest.split_once(", expected ").unwrap_or((rest, ""));
        return (expected_found(described, &found_words(found)), None);
    }
    if let Some(rest) = message.strip_prefix("invalid value: ") {
        let (found, _) = rest.split_once(", expected ").unwrap_or((rest, ""));
        return (expected_found(described, &found_words(found)), None);
    }
    if let Some(rest) = message.strip_prefix("invalid length ") {
        let (n, _) = rest.split_once(", expected ").unwrap_or((rest, ""));
        let found = n
            .parse::<usize>()
            .map_or_else(|_| format!("a list of {n}"), |n| list_of(n, path));
        return (expected_found(described, &found), None);
    }
    if message == "wanted string or table" || message.starts_with("wanted exactly 1 element") {
        return (
            format!(
                "expected {}",
                described.unwrap_or_else(|| "a name in quotes or a table".to_owned())
            ),
            None,
        );
    }
    if message.starts_with("duplicate key") {
        return ("this key is given twice".to_owned(), None);
    }
    (message.replace("variant", "value"), None)
}

/// "a list of 2 numbers" for `n` items of the list at `path`.
fn list_of(n: usize, path: &str) -> String {
    let item = match schema().shape(&format!("{path}.N")) {
        Some(Shape::Number) if n == 1 => "number",
        Some(Shape::Number) => "numbers",
        Some(Shape::List { .. }) if n == 1 => "list",
        Some(Shape::List { .. }) => "lists",
        _ if n == 1 => "value",
        _ => "values",
    };
    format!("a list of {n} {item}")
}

fn expected_found(described: Option<String>, found: &str) -> String {
    match described {
        Some(d) => format!("expected {d}, found {found}"),
        None => format!("unexpected {found}"),
    }
}

/// serde's `Unexpected` in plain words: `string "wide"` → `the text "wide"`.
fn found_words(found: &str) -> String {
    let inner = |prefix: &str| {
        found
            .strip_prefix(prefix)
            .map(|r| r.trim_matches('`').to_owned())
    };
    if let Some(text) = found.strip_prefix("string ") {
        format!("the text {text}")
    } else if let Some(n) = inner("integer ").or_else(|| inner("floating point ")) {
        let n = n.parse::<f64>().map_or(n, number);
        format!("the number {n}")
    } else if let Some(b) = inner("boolean ") {
        b
    } else if found == "sequence" {
        "a list".to_owned()
    } else if found == "map" {
        "a table".to_owned()
    } else {
        found.to_owned()
    }
}

/// `word`, and the text after `, expected` of a serde "unknown …" message.
fn split_expected(rest: &str) -> (&str, &str) {
    let (word, after) = rest.split_once('`').unwrap_or((rest, ""));
    let expected = after
        .strip_prefix(", expected one of ")
        .or_else(|| after.strip_prefix(", expected "))
        .unwrap_or("");
    (word, expected)
}

/// The names in "`a`, `b`, `c`" (or "`a` or `b`").
fn quoted_names(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect()
}

fn backticked(names: &[String]) -> String {
    and_list(&names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(number(600.0), "600");
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(-2.5), "-2.5");
        assert_eq!(number(1e-9), "1e-9");
        assert_eq!(number(1e20), "1e20");
        assert_eq!(number32(0.1), "0.1");
        assert_eq!(number(f64::from(0.1f32)), "0.10000000149011612");
    }

    #[test]
    fn suggestions_are_close_words_only() {
        let keys = ["type", "position", "direction", "intensity"];
        assert_eq!(did_you_mean("positon", keys), Some("position"));
        assert_eq!(did_you_mean("Postion", keys), Some("position"));
        assert_eq!(did_you_mean("tpye", keys), Some("type"));
        assert_eq!(did_you_mean("colour", keys), None);
        assert_eq!(
            did_you_mean("rubby", ["ruby", "gold", "brass"]),
            Some("ruby")
        );
    }

    #[test]
    fn lists_read_as_sentences() {
        let words = |w: &[&str]| w.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        assert_eq!(or_list(&words(&["a"])), "a");
        assert_eq!(or_list(&words(&["a", "b", "c"])), "a, b or c");
        assert_eq!(count(1, "object", "objects"), "1 object");
        assert_eq!(count(3, "vertex", "vertices"), "3 vertices");
    }
}
