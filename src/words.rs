//! Words for messages: counts with the right plural.

/// `n` and the noun, singular for one: `count(1, "snapshot")` is "1 snapshot".
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else if let Some(stem) = noun
        .strip_suffix('y')
        .filter(|s| !s.ends_with(['a', 'e', 'o']))
    {
        format!("{n} {stem}ies")
    } else if noun.ends_with('s') || noun.ends_with("sh") || noun.ends_with("ch") {
        format!("{n} {noun}es")
    } else {
        format!("{n} {noun}s")
    }
}

#[cfg(test)]
mod tests {
    use super::count;

    #[test]
    fn plurals() {
        assert_eq!(count(1, "snapshot"), "1 snapshot");
        assert_eq!(count(0, "snapshot"), "0 snapshots");
        assert_eq!(count(2, "face"), "2 faces");
        assert_eq!(count(3, "entry"), "3 entries");
        assert_eq!(count(3, "step"), "3 steps");
        assert_eq!(count(2, "patch"), "2 patches");
        assert_eq!(count(1, "vertex"), "1 vertex");
    }
}
