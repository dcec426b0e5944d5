-- Idempotency keys (server/src/http/idempotency.rs): the first answer to a create sent with an
-- `Idempotency-Key`, replayed to a retry with the same key, route and request.
--
-- - One row per (clinic, route, key): keys are the clinic's own, and the same key on another
--   route is another key. `route` is the method and the request's path (`POST /api/v1/patients`).
-- - `request_hash` is the SHA-256 of the request (query string and body): a retry with the same
--   key and another request is refused (422) instead of answered with the first one's result.
-- - `status` is NULL while the first request runs (a retry meanwhile answers 409); the row is
--   deleted when that request fails with a 5xx, so a retry can succeed, and pending rows are
--   deleted when the store opens (a crash interrupted them).
-- - Rows are kept 24 hours (`created_at`, Unix seconds), then deleted on the next claim.

CREATE TABLE idempotency_keys (
    clinic_id     TEXT NOT NULL REFERENCES clinics (id),
    route         TEXT NOT NULL CHECK (length(route) BETWEEN 1 AND 2048),
    key           TEXT NOT NULL CHECK (length(key) BETWEEN 1 AND 255),
    request_hash  BLOB NOT NULL CHECK (length(request_hash) = 32),
    status        INTEGER CHECK (status IS NULL OR status BETWEEN 200 AND 499),
    headers       TEXT CHECK (headers IS NULL OR json_valid(headers)),
    body          BLOB,
    created_at    INTEGER NOT NULL,
    PRIMARY KEY (clinic_id, route, key),
    CHECK ((status IS NULL) = (headers IS NULL) AND (status IS NULL) = (body IS NULL))
) STRICT;

CREATE INDEX idempotency_keys_created ON idempotency_keys (created_at);
