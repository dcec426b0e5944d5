-- The audit trail (server/src/store/audit.rs, server/src/http/audit.rs): one row for every
-- access to the API under /api/v1 (a read, a list or search, an export, a file download, a
-- creation, change or deletion, a sign-in, a denied attempt). Append-only: the triggers below
-- make the database itself refuse UPDATE and DELETE on it.
--
-- - `seq` orders the rows (list cursors); `at` is UTC RFC 3339 with milliseconds, written by
--   SQLite when the row goes in.
-- - `clinic_id` is the clinic the request acted for; NULL when it is not known (a request
--   without valid credentials, a failed sign-in). No foreign key: a row must never be refused
--   because of what it names, and clinics are never removed.
-- - `actor` is who: `user:ID` or `token:ID` (access::Principal::audit_name), or `anonymous`;
--   `actor_name` is that user's or token's name as it was then (names can change later).
-- - `action` is `KIND.VERB`: KIND is what the request is about (`patient`, `session`,
--   `recording`, `fit`, `profile`, `simulation`, `auth`, `user`, `token`, `audit`, or `api`
--   for a path no route has); VERB is `list` (a list or search), `read`, `create`, `update`,
--   `delete`, or the operation's own: `recording.upload`, `recording.file` (the original
--   bytes), `fit.export` (curves as CSV or .mot), `simulation.run`, `auth.sign_in`,
--   `auth.sign_out`, ... (server/src/http/audit.rs, `action`, is the table).
-- - `resource` is the API path of what was accessed (`/api/v1/patients/ID`; a created
--   resource's own path; for lists and searches the request's path with its query string).
-- - `outcome` is `ok` (2xx, 3xx), `denied` (401, 403) or `failed` (anything else), and
--   `status` the HTTP status answered.
-- - `request_id` is the request's `x-request-id` (the client's, or the one the service made);
--   `client` the client's IP address (NULL for requests made in process, such as the demo
--   data); `detail` what else a row needs to be understood: why access was denied, the user
--   name a failed sign-in tried.
-- - A change of patient data and its row are written in the same transaction.

CREATE TABLE audit_log (
    seq         INTEGER PRIMARY KEY,
    at          TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    clinic_id   TEXT CHECK (clinic_id IS NULL OR length(clinic_id) = 36),
    actor       TEXT NOT NULL CHECK (actor = 'anonymous' OR actor GLOB 'user:?*'
                                     OR actor GLOB 'token:?*'),
    actor_name  TEXT CHECK (actor_name IS NULL OR length(actor_name) <= 200),
    action      TEXT NOT NULL CHECK (action GLOB '[a-z]*.[a-z]*' AND length(action) <= 64),
    resource    TEXT NOT NULL CHECK (length(resource) BETWEEN 1 AND 4096),
    outcome     TEXT NOT NULL CHECK (outcome IN ('ok', 'denied', 'failed')),
    status      INTEGER NOT NULL CHECK (status BETWEEN 100 AND 599),
    request_id  TEXT CHECK (request_id IS NULL OR length(request_id) <= 200),
    client      TEXT CHECK (client IS NULL OR length(client) <= 64),
    detail      TEXT CHECK (detail IS NULL OR length(detail) <= 500)
) STRICT;

-- The filters of GET /api/v1/audit, each within a clinic; an index ends with the rowid
-- (`seq`), so each answers in list order.
CREATE INDEX audit_log_clinic ON audit_log (clinic_id);
CREATE INDEX audit_log_resource ON audit_log (clinic_id, resource);
CREATE INDEX audit_log_actor ON audit_log (clinic_id, actor);
CREATE INDEX audit_log_action ON audit_log (clinic_id, action);
CREATE INDEX audit_log_at ON audit_log (clinic_id, at);

CREATE TRIGGER audit_log_no_update BEFORE UPDATE ON audit_log
BEGIN
    SELECT RAISE(ABORT, 'the audit log is append-only: rows cannot be changed');
END;

CREATE TRIGGER audit_log_no_delete BEFORE DELETE ON audit_log
BEGIN
    SELECT RAISE(ABORT, 'the audit log is append-only: rows cannot be deleted');
END;

-- `INSERT OR REPLACE` (or an UPSERT) onto an existing `seq` would delete the old row without
-- firing the DELETE trigger: refused too.
CREATE TRIGGER audit_log_no_replace BEFORE INSERT ON audit_log
WHEN EXISTS (SELECT 1 FROM audit_log WHERE seq = NEW.seq)
BEGIN
    SELECT RAISE(ABORT, 'the audit log is append-only: rows cannot be replaced');
END;
