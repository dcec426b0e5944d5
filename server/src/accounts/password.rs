//! Password hashes: argon2id (RFC 9106) in PHC string form, with the parameters OWASP's
//! Password Storage Cheat Sheet recommends as its first choice: 19 MiB of memory
//! (m = 19456 KiB), 2 passes (t = 2), 1 lane (p = 1), a 16-byte random salt per hash.
//! A hash takes some tens of milliseconds of one core and 19 MiB: blocking work, which async
//! callers run with `tokio::task::spawn_blocking`.
//!
//! Verification reads the parameters from the stored hash, so hashes made with other
//! parameters keep working if these change.

use argon2::password_hash::{PasswordHasher, PasswordVerifier};
use argon2::{Algorithm, Argon2, Params, Version};

/// Memory per hash, KiB (OWASP: 19 MiB).
pub const MEMORY_KIB: u32 = 19 * 1024;
/// Passes over the memory (OWASP: 2 with 19 MiB).
pub const PASSES: u32 = 2;
/// Lanes (OWASP: 1).
pub const LANES: u32 = 1;

fn hasher() -> Argon2<'static> {
    let params = Params::new(MEMORY_KIB, PASSES, LANES, None)
        .expect("the argon2 parameters are constants within argon2's bounds");
    Argon2::new(Algorithm::Argon2id, Version::V0x13, params)
}

/// The argon2id PHC string of `password` with a new random salt
/// (`$argon2id$v=19$m=19456,t=2,p=1$SALT$HASH`).
pub fn hash(password: &str) -> String {
    hasher()
        .hash_password(password.as_bytes())
        .expect("hashing cannot fail with valid constant parameters and an OS random source")
        .to_string()
}

/// Whether `password` matches `phc` (false also for a hash that cannot be read).
pub fn verify(password: &str, phc: &str) -> bool {
    hasher().verify_password(password.as_bytes(), phc).is_ok()
}

/// A hash of a password nobody knows, made once: sign-in verifies against it when the user
/// name is unknown, so that an unknown name costs the same time as a wrong password.
pub fn dummy_hash() -> &'static str {
    static DUMMY: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    DUMMY.get_or_init(|| hash(&crate::accounts::secret::new_secret()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hash_verifies_its_password_only() {
        let phc = hash("correct horse battery staple");
        assert!(phc.starts_with("$argon2id$v=19$m=19456,t=2,p=1$"), "{phc}");
        assert!(verify("correct horse battery staple", &phc));
        assert!(!verify("correct horse battery stapl", &phc));
        assert!(!verify("correct horse battery staple", "not a hash"));
        // The salt is new each time.
        assert_ne!(phc, hash("correct horse battery staple"));
    }

    #[test]
    fn hashes_with_other_parameters_still_verify() {
        let other = Argon2::new(
            Algorithm::Argon2id,
            Version::V0x13,
            Params::new(8 * 1024, 1, 1, None).unwrap(),
        )
        .hash_password(b"an older password hash")
        .unwrap()
        .to_string();
        assert!(other.contains("m=8192,t=1,p=1"));
        assert!(verify("an older password hash", &other));
    }

    #[test]
    fn the_dummy_hash_matches_no_likely_password() {
        assert!(!verify("", dummy_hash()));
        assert!(!verify("password", dummy_hash()));
    }
}
