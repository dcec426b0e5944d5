//! Sign-in rate limiting, in memory: after [`SignInLimits::per_name`] failed sign-ins for a
//! user name, or [`SignInLimits::per_address`] from a client address, within
//! [`SignInLimits::window`], sign-in answers 429 with `Retry-After` until that window (which
//! began at the first failure) has passed, without checking the password. A success resets
//! the name's count (not the address's: one valid account must not reset an address that
//! guesses others' passwords).
//!
//! - Names are counted case-insensitively (as users are found); addresses by IP, IPv6 by its
//!   /64 (one host usually has a whole /64). Behind a reverse proxy every client has the
//!   proxy's address: the per-address limit then counts all clients together, and the
//!   per-name limit still holds.
//! - Bounded memory: each table holds at most [`SignInLimits::max_entries`]; when one is full,
//!   windows that have passed are dropped, then the oldest window. Flooding the table with
//!   names can thus end another name's window early, which the per-address limit bounds.
//! - A name being locked out by someone else's failures is the price of the per-name limit:
//!   it lasts one window at most.

use std::collections::HashMap;
use std::hash::Hash;
use std::net::IpAddr;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The limits (`AppConfig::sign_in_limits`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SignInLimits {
    pub per_name: u32,
    pub per_address: u32,
    pub window: Duration,
    pub max_entries: usize,
}

impl Default for SignInLimits {
    fn default() -> SignInLimits {
        SignInLimits {
            per_name: 5,
            per_address: 20,
            window: Duration::from_secs(15 * 60),
            max_entries: 10_000,
        }
    }
}

/// Failures since `start`.
#[derive(Debug, Clone, Copy)]
struct Window {
    start: Instant,
    failures: u32,
}

/// One table of windows, bounded.
#[derive(Debug)]
struct Table<K> {
    windows: HashMap<K, Window>,
}

impl<K: Hash + Eq + Clone> Table<K> {
    fn new() -> Table<K> {
        Table {
            windows: HashMap::new(),
        }
    }

    /// How long `key` is still refused, if it is.
    fn blocked(&self, key: &K, limit: u32, window: Duration, now: Instant) -> Option<Duration> {
        let w = self.windows.get(key)?;
        let end = w.start + window;
        (w.failures >= limit && now < end).then(|| end - now)
    }

    fn fail(&mut self, key: K, limits: &SignInLimits, now: Instant) {
        if let Some(w) = self.windows.get_mut(&key) {
            if now < w.start + limits.window {
                w.failures = w.failures.saturating_add(1);
            } else {
                *w = Window {
                    start: now,
                    failures: 1,
                };
            }
            return;
        }
        if self.windows.len() >= limits.max_entries {
            self.windows.retain(|_, w| now < w.start + limits.window);
        }
        if self.windows.len() >= limits.max_entries
            && let Some(oldest) = self
                .windows
                .iter()
                .min_by_key(|(_, w)| w.start)
                .map(|(k, _)| k.clone())
        {
            self.windows.remove(&oldest);
        }
        self.windows.insert(
            key,
            Window {
                start: now,
                failures: 1,
            },
        );
    }
}

/// The limiter: shared by every request (`AppState::sign_in_limiter`).
#[derive(Debug)]
pub struct SignInLimiter {
    limits: SignInLimits,
    tables: Mutex<(Table<String>, Table<IpAddr>)>,
}

/// The key of an address: IPv4 whole, IPv6 by its /64.
fn address_key(ip: IpAddr) -> IpAddr {
    match ip {
        IpAddr::V4(_) => ip,
        IpAddr::V6(v6) => match v6.to_ipv4_mapped() {
            Some(v4) => IpAddr::V4(v4),
            None => {
                let mut s = v6.segments();
                s[4..].fill(0);
                IpAddr::V6(s.into())
            }
        },
    }
}

impl SignInLimiter {
    pub fn new(limits: SignInLimits) -> SignInLimiter {
        SignInLimiter {
            limits,
            tables: Mutex::new((Table::new(), Table::new())),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, (Table<String>, Table<IpAddr>)> {
        // A panic while holding the lock leaves plain counters: still usable.
        self.tables.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// `Some(wait)` if a sign-in as `name` from `address` must be refused for `wait` (the
    /// tests' look at the tables; requests use [`SignInLimiter::begin`]).
    #[cfg(test)]
    pub fn blocked(&self, name: &str, address: Option<IpAddr>, now: Instant) -> Option<Duration> {
        let tables = self.lock();
        let l = &self.limits;
        let by_name = tables
            .0
            .blocked(&name.to_lowercase(), l.per_name, l.window, now);
        let by_address = address.and_then(|a| {
            tables
                .1
                .blocked(&address_key(a), l.per_address, l.window, now)
        });
        by_name.max(by_address)
    }

    /// Counts a failed sign-in (for the tests; [`SignInLimiter::begin`] counts requests').
    #[cfg(test)]
    pub fn failed(&self, name: &str, address: Option<IpAddr>, now: Instant) {
        let mut tables = self.lock();
        tables.0.fail(name.to_lowercase(), &self.limits, now);
        if let Some(a) = address {
            tables.1.fail(address_key(a), &self.limits, now);
        }
    }

    /// Starts a sign-in attempt as `name` from `address`: refused with how long to wait, or
    /// counted at once as a failure (before its password is checked) and let through. The
    /// check and the count are one step under the lock, so attempts in flight at the same
    /// time cannot all pass a check made before any of them failed: at most the limit's
    /// worth of passwords are ever checked per window. A success then takes its count back
    /// ([`SignInLimiter::succeeded`]).
    pub fn begin(&self, name: &str, address: Option<IpAddr>, now: Instant) -> Result<(), Duration> {
        let mut tables = self.lock();
        let l = &self.limits;
        let name = name.to_lowercase();
        let address = address.map(address_key);
        let by_name = tables.0.blocked(&name, l.per_name, l.window, now);
        let by_address = address.and_then(|a| tables.1.blocked(&a, l.per_address, l.window, now));
        if let Some(wait) = by_name.max(by_address) {
            return Err(wait);
        }
        tables.0.fail(name, l, now);
        if let Some(a) = address {
            tables.1.fail(a, l, now);
        }
        Ok(())
    }

    /// A successful sign-in (an attempt [`SignInLimiter::begin`] counted): the name's count
    /// starts again, and the address's count loses this attempt.
    pub fn succeeded(&self, name: &str, address: Option<IpAddr>) {
        let mut tables = self.lock();
        tables.0.windows.remove(&name.to_lowercase());
        if let Some(w) = address.and_then(|a| tables.1.windows.get_mut(&address_key(a))) {
            w.failures = w.failures.saturating_sub(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINUTE: Duration = Duration::from_secs(60);

    fn limiter(max_entries: usize) -> SignInLimiter {
        SignInLimiter::new(SignInLimits {
            max_entries,
            ..SignInLimits::default()
        })
    }

    #[test]
    fn five_failures_for_a_name_block_it_until_the_window_passes() {
        let l = limiter(100);
        let t0 = Instant::now();
        for i in 0..5 {
            assert_eq!(l.blocked("Alice", None, t0), None, "after {i} failures");
            l.failed("alice", None, t0 + Duration::from_secs(i));
        }
        // The window began at the first failure: 15 minutes from t0.
        assert_eq!(l.blocked("ALICE", None, t0 + MINUTE), Some(14 * MINUTE));
        assert_eq!(l.blocked("bob", None, t0 + MINUTE), None);
        assert_eq!(l.blocked("alice", None, t0 + 15 * MINUTE), None);
        // A failure after the window starts a new one.
        l.failed("alice", None, t0 + 16 * MINUTE);
        assert_eq!(l.blocked("alice", None, t0 + 16 * MINUTE), None);
    }

    #[test]
    fn a_success_resets_the_name_but_not_the_address() {
        let l = limiter(100);
        let t0 = Instant::now();
        let ip: IpAddr = "192.0.2.7".parse().unwrap();
        for i in 0..20 {
            l.failed(if i < 4 { "alice" } else { "x" }, Some(ip), t0);
        }
        l.succeeded("alice", None);
        l.failed("alice", None, t0);
        assert_eq!(l.blocked("alice", None, t0), None);
        assert_eq!(l.blocked("alice", Some(ip), t0), Some(15 * MINUTE));
        let other: IpAddr = "192.0.2.8".parse().unwrap();
        assert_eq!(l.blocked("alice", Some(other), t0), None);
    }

    #[test]
    fn ipv6_addresses_count_by_their_64() {
        let l = limiter(100);
        let t0 = Instant::now();
        for i in 0..20 {
            let ip: IpAddr = format!("2001:db8:1:2::{i:x}").parse().unwrap();
            l.failed(&format!("n{i}"), Some(ip), t0);
        }
        let same: IpAddr = "2001:db8:1:2:ffff::1".parse().unwrap();
        let other: IpAddr = "2001:db8:1:3::1".parse().unwrap();
        assert!(l.blocked("z", Some(same), t0).is_some());
        assert!(l.blocked("z", Some(other), t0).is_none());
    }

    #[test]
    fn the_tables_stay_bounded() {
        let l = limiter(10);
        let t0 = Instant::now();
        for i in 0..1000 {
            l.failed(&format!("name{i}"), None, t0 + Duration::from_millis(i));
        }
        let tables = l.lock();
        assert_eq!(tables.0.windows.len(), 10);
        // The newest are kept.
        assert!(tables.0.windows.contains_key("name999"));
        assert!(!tables.0.windows.contains_key("name0"));
    }

    #[test]
    fn attempts_in_flight_at_once_pass_only_up_to_the_limit() {
        let l = SignInLimiter::new(SignInLimits::default());
        let t0 = Instant::now();
        let ip: IpAddr = "192.0.2.7".parse().unwrap();
        // Twenty attempts begin before any of them has checked its password.
        let passed = (0..20)
            .filter(|_| l.begin("alice", Some(ip), t0).is_ok())
            .count();
        assert_eq!(passed, 5);
        assert_eq!(l.begin("alice", Some(ip), t0), Err(15 * MINUTE));
        // One of the five succeeds: the name starts again, the address keeps the other four.
        l.succeeded("alice", Some(ip));
        assert_eq!(l.begin("alice", Some(ip), t0), Ok(()));
        let more = (0..40)
            .filter(|i| l.begin(&format!("n{i}"), Some(ip), t0).is_ok())
            .count();
        assert_eq!(more, 20 - 5);
    }
}
