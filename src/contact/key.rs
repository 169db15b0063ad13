//! A state's key: a short name derived from its contact set alone, so that it is the same for the
//! same state in every run of a task — any sample count, seed, shard or backend — where the
//! report id (a rank by count) is not.

/// The key of the state whose contacts are `labels` (as reports write them,
/// `face / vertex` or `edge x edge`, in any order): `s` and 10 hexadecimal digits of the FNV-1a
/// (64-bit) digest of the sorted labels joined by line breaks. 40 bits: among 10⁴ states of one
/// task, two share a key with a probability of 5·10⁻⁵.
pub fn state_key<S: AsRef<str>>(labels: &[S]) -> String {
    let mut sorted: Vec<&str> = labels.iter().map(AsRef::as_ref).collect();
    sorted.sort_unstable();
    let digest = crate::task::digest(sorted.join("\n").as_bytes());
    format!("s{:010x}", digest >> 24)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_is_the_contact_set_s_and_nothing_else() {
        let a = state_key(&["block:+z / peg:-x-y-z", "block:+z / peg:-x+y-z"]);
        assert_eq!(
            a,
            state_key(&["block:+z / peg:-x+y-z", "block:+z / peg:-x-y-z"])
        );
        assert_ne!(a, state_key(&["block:+z / peg:-x-y-z"]));
        assert_eq!(a.len(), 11);
        assert!(a.starts_with('s') && a[1..].chars().all(|c| c.is_ascii_hexdigit()));
        // Pinned (computed independently, in Python): a key written in a script or a CI check
        // must not change between versions.
        assert_eq!(state_key(&["plane:+z / cube:-x-y-z"]), "sf769584f5a");
        assert_eq!(a, "s273fecc2ae");
    }
}
