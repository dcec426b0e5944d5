-- Accounts (server/src/store/accounts.rs): users who sign in on the page, API tokens for clinic
-- software, the page's sign-in sessions, and the one-time links that set up a clinic's first
-- admin. The conventions of 0001_initial.sql hold (STRICT, UUID ids, RFC 3339 UTC times with
-- milliseconds written by SQLite); in addition:
-- - A user's `name` is unique across the whole database, whatever its letter case (ASCII):
--   signing in gives a name and a password, not a clinic, so the name alone finds the user.
-- - Secrets (token, session, setup link) are never stored: only the SHA-256 of the secret's
--   text, lower-case hex, by which a request's secret is looked up.
-- - Rows are never deleted: a token is revoked, a session ended, a user disabled, a setup link
--   used; the row stays for the audit trail's references.

CREATE TABLE users (
    id             TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id      TEXT NOT NULL REFERENCES clinics (id),
    name           TEXT NOT NULL COLLATE NOCASE UNIQUE CHECK (length(name) BETWEEN 1 AND 100),
    role           TEXT NOT NULL CHECK (role IN ('admin', 'clinician', 'viewer')),
    -- The argon2id hash in PHC string form: `$argon2id$v=19$m=...,t=...,p=...$salt$hash`.
    password_hash  TEXT NOT NULL CHECK (password_hash GLOB '$argon2id$*' AND length(password_hash) <= 512),
    created_at     TEXT NOT NULL,
    updated_at     TEXT NOT NULL,
    version        INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    -- Set when the user may no longer sign in; their sessions then stop working too.
    disabled_at    TEXT,
    UNIQUE (id, clinic_id)
) STRICT;

CREATE INDEX users_list ON users (clinic_id);

CREATE TABLE api_tokens (
    id             TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id      TEXT NOT NULL REFERENCES clinics (id),
    name           TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 100),
    role           TEXT NOT NULL CHECK (role IN ('admin', 'clinician', 'viewer')),
    secret_sha256  TEXT NOT NULL UNIQUE CHECK (length(secret_sha256) = 64 AND secret_sha256 NOT GLOB '*[^0-9a-f]*'),
    created_at     TEXT NOT NULL,
    -- NULL: never expires. A token is valid while now < expires_at.
    expires_at     TEXT,
    revoked_at     TEXT
) STRICT;

CREATE INDEX api_tokens_list ON api_tokens (clinic_id);

CREATE TABLE web_sessions (
    id                TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    user_id           TEXT NOT NULL REFERENCES users (id),
    secret_sha256     TEXT NOT NULL UNIQUE CHECK (length(secret_sha256) = 64 AND secret_sha256 NOT GLOB '*[^0-9a-f]*'),
    -- The SHA-256 of the session's CSRF token (the `X-CSRF-Token` header must hash to it).
    csrf_sha256       TEXT NOT NULL CHECK (length(csrf_sha256) = 64 AND csrf_sha256 NOT GLOB '*[^0-9a-f]*'),
    created_at        TEXT NOT NULL,
    last_seen_at      TEXT NOT NULL,
    -- The limits in force when the session began: unused for `idle_seconds`, it stops working;
    -- at `expires_at` it stops whatever its use.
    idle_seconds      INTEGER NOT NULL CHECK (idle_seconds >= 1),
    expires_at        TEXT NOT NULL,
    -- Signed out, or ended by a password change.
    ended_at          TEXT
) STRICT;

CREATE INDEX web_sessions_user ON web_sessions (user_id);

-- The one-time links that let a clinic's first admin choose a name and password
-- (`/setup.html#token=...`), printed by `exofit serve` while no user exists.
CREATE TABLE setup_links (
    id             TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id      TEXT NOT NULL REFERENCES clinics (id),
    secret_sha256  TEXT NOT NULL UNIQUE CHECK (length(secret_sha256) = 64 AND secret_sha256 NOT GLOB '*[^0-9a-f]*'),
    created_at     TEXT NOT NULL,
    expires_at     TEXT NOT NULL,
    -- Set when redeemed (or replaced by a newer link): a link works once.
    used_at        TEXT,
    -- The admin it created.
    user_id        TEXT REFERENCES users (id)
) STRICT;
