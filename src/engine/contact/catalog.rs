//! The registered parts and their keys as Markdown tables: the contact-model section of
//! `docs/case-file.md` (kept equal to [`markdown`] by a test) and `tumble models`.

use super::part::{Axis, Key, KeyKind};
use super::parts;
use std::fmt::Write;

/// The axis in words, for the tables.
fn axis_title(axis: Axis) -> &'static str {
    match axis {
        Axis::Elastic => "elastic normal law",
        Axis::Damping => "normal damping",
        Axis::Tangential => "tangential law",
        Axis::History => "history correction",
        Axis::Rolling => "rolling resistance",
        Axis::Adhesion => "adhesion",
    }
}

/// `text` safe inside a Markdown table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// Every registered part, by axis, with its keys.
pub fn markdown() -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| `[model]` key | axis | part | what it computes |\n|---|---|---|---|"
    );
    for axis in Axis::ALL {
        for p in parts::infos(axis) {
            let _ = writeln!(
                s,
                "| `{}` | {} | `\"{}\"` | {} |",
                axis.key(),
                axis_title(axis),
                p.name,
                cell(p.summary)
            );
        }
    }
    for w in crate::features::wear::INFOS {
        let _ = writeln!(
            s,
            "| `wear` | wear (no force; any of them, as a list) | `\"{}\"` | {} |",
            w.name,
            cell(w.summary)
        );
    }
    let shorthands: Vec<String> = parts::infos(Axis::Damping)
        .iter()
        .filter_map(|p| {
            p.shorthand.map(|sh| {
                format!(
                    "`normal = \"{}\"` is `normal = \"{}\"` with `normal_damping = \"{}\"`",
                    sh.name, sh.elastic, p.name
                )
            })
        })
        .collect();
    let _ = writeln!(
        s,
        "\nThe paper's normal laws are named by one word: {}.",
        shorthands.join("; ")
    );
    let _ = writeln!(
        s,
        "\nThe keys each part reads (a key no selected part reads is an error):\n\n\
         | key | in | read by | default | unit | meaning |\n|---|---|---|---|---|---|"
    );
    for axis in Axis::ALL {
        for p in parts::infos(axis) {
            for (section, keys) in [("`[model]`", p.model_keys), ("`[[pair]]`", p.pair_keys)] {
                for k in keys {
                    let reader = format!("{} = \"{}\"", axis.key(), p.name);
                    let _ = writeln!(s, "{}", key_row(k, section, &reader));
                }
            }
        }
    }
    for w in crate::features::wear::INFOS {
        for k in w.pair_keys {
            let reader = format!("wear = \"{}\"", w.name);
            let _ = writeln!(s, "{}", key_row(k, "`[[pair]]`", &reader));
        }
    }
    s
}

/// A key's row of the key table: name, section, the part that reads it (`reader`), default,
/// unit, meaning with its condition.
fn key_row(k: &Key, section: &str, reader: &str) -> String {
    let default = match k.kind {
        KeyKind::Choice(options) => format!(
            "`\"{}\"`{}",
            options[0],
            if options.len() > 1 {
                format!(
                    " (or {})",
                    options[1..]
                        .iter()
                        .map(|o| format!("`\"{o}\"`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            }
        ),
        _ => k.default_text(),
    };
    let condition = match k.kind {
        KeyKind::Choice(_) => String::new(),
        _ => format!(" ({})", k.condition()),
    };
    format!(
        "| `{}` | {section} | `{reader}` | {} | {} | {}{condition} |",
        k.name,
        cell(&default),
        k.unit,
        cell(k.doc),
    )
}
