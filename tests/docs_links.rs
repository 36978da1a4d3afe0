//! Every relative link in README.md and docs/*.md names a file that exists, and every
//! `#anchor` one names a heading of its target: a moved section leaves no dead link behind.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

/// The targets of the Markdown links `[text](target)` in `text`, outside code blocks.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_code = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            match after.find(')') {
                Some(j) => {
                    out.push(after[..j].to_string());
                    rest = &after[j + 1..];
                }
                None => break,
            }
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, spaces to '-', punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| l.starts_with('#'))
        .map(|l| anchor(l.trim_start_matches('#')))
        .collect()
}

fn documents(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[test]
fn every_relative_link_in_the_docs_resolves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut dead = Vec::new();
    let mut checked = 0;
    for doc in documents(root) {
        let text = std::fs::read_to_string(&doc).unwrap();
        for target in links(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, fragment) = match target.split_once('#') {
                Some((p, f)) => (p, Some(f)),
                None => (target.as_str(), None),
            };
            let file = if path.is_empty() {
                doc.clone()
            } else {
                doc.parent().unwrap().join(path)
            };
            checked += 1;
            if !file.exists() {
                dead.push(format!("{}: {target} (no such file)", doc.display()));
                continue;
            }
            if let Some(fragment) = fragment
                && file.extension().is_some_and(|e| e == "md")
            {
                let target_text = std::fs::read_to_string(&file).unwrap();
                if !anchors(&target_text).iter().any(|a| a == fragment) {
                    dead.push(format!("{}: {target} (no such heading)", doc.display()));
                }
            }
        }
    }
    assert!(checked > 10, "only {checked} links found");
    assert!(dead.is_empty(), "dead links:\n{}", dead.join("\n"));
}

#[test]
fn the_anchor_rule_is_githubs() {
    assert_eq!(anchor(" The paper's machines"), "the-papers-machines");
    assert_eq!(anchor("hydraulic-25kN"), "hydraulic-25kn");
    assert_eq!(
        links("see [a](docs/a.md#x) and [b](b.md)\n```\n[c](c.md)\n```"),
        ["docs/a.md#x", "b.md"]
    );
}

#[test]
fn every_machine_presets_source_is_a_heading_of_its_page() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let catalogue = std::fs::read_to_string(root.join("catalogue.toml")).unwrap();
    let sources: Vec<&str> = catalogue
        .lines()
        .filter_map(|l| l.trim().strip_prefix("source = \""))
        .filter_map(|l| l.split('"').next())
        .collect();
    assert!(sources.len() >= 6, "{sources:?}");
    for source in sources {
        let (path, fragment) = source.split_once('#').unwrap();
        let text = std::fs::read_to_string(root.join(path)).unwrap();
        assert!(anchors(&text).iter().any(|a| a == fragment), "{source}");
    }
}
