//! Who is asking: the types every layer shares once a request is authenticated.
//!
//! - [`Role`]: what a user or token may do (`admin` ⊃ `clinician` ⊃ `viewer`), and
//!   [`Access`]: what an operation needs;
//! - [`Principal`]: the user (signed in on the page) or API token behind a request;
//! - [`ClinicId`]: the clinic a request acts for (every query is scoped by it);
//! - [`Actor`]: a principal, its clinic and its role: what the authentication layer
//!   (`http::auth`) puts in a request's extensions, what handlers scope every query by
//!   (`http::clinic`), and what the audit trail records.

use serde::{Deserialize, Serialize};

/// A user's or token's role. Ordered: each role may do everything the ones before it may.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Reads patient data.
    Viewer,
    /// Reads and writes patient data.
    Clinician,
    /// A clinician who also manages the clinic's users and tokens and reads the audit trail.
    Admin,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Viewer, Role::Clinician, Role::Admin];

    /// The role's name as stored and shown (`admin`, `clinician`, `viewer`).
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Viewer => "viewer",
            Role::Clinician => "clinician",
            Role::Admin => "admin",
        }
    }

    /// Whether this role may do what `needed` may.
    pub fn includes(self, needed: Role) -> bool {
        self >= needed
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Role {
    type Err = String;
    fn from_str(text: &str) -> Result<Role, String> {
        Role::ALL
            .into_iter()
            .find(|r| r.as_str() == text)
            .ok_or_else(|| format!("unknown role {text:?}: expected admin, clinician or viewer"))
    }
}

/// What an operation needs (each route declares it: `crate::audit::AuditAction::access`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// No credentials: health, the document and its docs, the page, sign-in and setup.
    Public,
    /// An actor with this role or a higher one.
    Needs(Role),
}

/// The user or API token behind a request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Principal {
    /// A user signed in on the page (a session cookie).
    User { id: String, name: String },
    /// Clinic software with an API token (`Authorization: Bearer ...`).
    Token { id: String, name: String },
}

impl Principal {
    /// How the audit trail names it: `user:ID` or `token:ID`.
    pub fn audit_name(&self) -> String {
        match self {
            Principal::User { id, .. } => format!("user:{id}"),
            Principal::Token { id, .. } => format!("token:{id}"),
        }
    }
}

/// The clinic a request acts for: every query is scoped by it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClinicId(pub String);

impl ClinicId {
    pub fn default_clinic() -> ClinicId {
        ClinicId(DEFAULT_CLINIC_ID.to_string())
    }
}

/// The clinic the first migration inserts: a fresh database's only clinic, the first admin's.
pub const DEFAULT_CLINIC_ID: &str = "00000000-0000-4000-8000-000000000001";

/// An authenticated caller: who, for which clinic, with which role.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Actor {
    pub principal: Principal,
    pub clinic: ClinicId,
    pub role: Role,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_nest_and_parse() {
        assert!(Role::Admin.includes(Role::Clinician));
        assert!(Role::Clinician.includes(Role::Viewer));
        assert!(!Role::Viewer.includes(Role::Clinician));
        assert!(!Role::Clinician.includes(Role::Admin));
        for role in Role::ALL {
            assert_eq!(role.as_str().parse::<Role>(), Ok(role));
        }
        assert!("root".parse::<Role>().is_err());
    }
}
