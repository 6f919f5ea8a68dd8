//! `--list-scenes`: every scene with its one line, and the short names.

use super::terminal::say;
use anyhow::Result;
use confine::scene::catalog;

/// Prints the scenes.
pub fn print_scenes() -> Result<()> {
    let listings = catalog::list();
    let width = listings.iter().map(|l| l.name.len()).max().unwrap_or(0);
    for listing in listings {
        say(&format!("{:width$}  {}", listing.name, listing.description))?;
    }
    let aliases: Vec<String> = catalog::ALIASES
        .iter()
        .map(|(alias, target)| format!("{alias} = {target}"))
        .collect();
    say(&format!("\nshort names: {}", aliases.join(", ")))
}
