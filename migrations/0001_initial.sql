-- exofit's first schema: clinics, patients, sessions, recordings, fits, device profiles.
--
-- Conventions, for every table:
-- - STRICT, so a value of the wrong type is refused instead of stored; NOT NULL and CHECK
--   constraints repeat the API's validation as a backstop (SQLite stores NaN as NULL: the
--   NOT NULL and range checks keep non-finite numbers out).
-- - `id` is an opaque UUID v4 in text form, never a sequence.
-- - Every row that holds patient data carries `clinic_id`; until accounts exist there is one
--   clinic, inserted below. Children repeat their parent's clinic and a composite foreign key
--   makes them agree.
-- - `version` starts at 1 and grows by one with every change: it is the ETag.
-- - Deletion is soft: `deleted_at` is set and the row stays.
-- - Times are UTC RFC 3339 text with milliseconds, written by SQLite itself.

CREATE TABLE clinics (
    id          TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    name        TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 200),
    created_at  TEXT NOT NULL,
    updated_at  TEXT NOT NULL,
    version     INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    deleted_at  TEXT
) STRICT;

-- The one clinic every row belongs to until accounts exist (server/src/store/mod.rs names it).
INSERT INTO clinics (id, name, created_at, updated_at)
VALUES ('00000000-0000-4000-8000-000000000001', 'Default clinic',
        strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), strftime('%Y-%m-%dT%H:%M:%fZ', 'now'));

CREATE TABLE patients (
    id            TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id     TEXT NOT NULL REFERENCES clinics (id),
    identifier    TEXT NOT NULL CHECK (length(identifier) BETWEEN 1 AND 100),
    display_name  TEXT CHECK (display_name IS NULL OR length(display_name) BETWEEN 1 AND 200),
    birth_year    INTEGER CHECK (birth_year IS NULL OR birth_year BETWEEN 1900 AND 2100),
    sex           TEXT CHECK (sex IS NULL OR sex IN ('female', 'male', 'other', 'unknown')),
    height_m      REAL CHECK (height_m IS NULL OR height_m BETWEEN 0.5 AND 2.5),
    mass_kg       REAL CHECK (mass_kg IS NULL OR mass_kg BETWEEN 10 AND 300),
    thigh_mm      REAL CHECK (thigh_mm IS NULL OR thigh_mm BETWEEN 150 AND 700),
    shank_mm      REAL CHECK (shank_mm IS NULL OR shank_mm BETWEEN 150 AND 700),
    notes         TEXT CHECK (notes IS NULL OR length(notes) <= 10000),
    created_at    TEXT NOT NULL,
    updated_at    TEXT NOT NULL,
    version       INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    deleted_at    TEXT,
    UNIQUE (id, clinic_id)
) STRICT;

-- A patient's identifier is unique within the clinic among patients not deleted.
CREATE UNIQUE INDEX patients_identifier ON patients (clinic_id, identifier) WHERE deleted_at IS NULL;
-- Lists are oldest first: rowid order (an index ends with the rowid).
CREATE INDEX patients_list ON patients (clinic_id);

CREATE TABLE sessions (
    id          TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id   TEXT NOT NULL REFERENCES clinics (id),
    patient_id  TEXT NOT NULL,
    date        TEXT NOT NULL CHECK (date GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]'),
    clinician   TEXT CHECK (clinician IS NULL OR length(clinician) BETWEEN 1 AND 200),
    height_m    REAL CHECK (height_m IS NULL OR height_m BETWEEN 0.5 AND 2.5),
    mass_kg     REAL CHECK (mass_kg IS NULL OR mass_kg BETWEEN 10 AND 300),
    thigh_mm    REAL CHECK (thigh_mm IS NULL OR thigh_mm BETWEEN 150 AND 700),
    shank_mm    REAL CHECK (shank_mm IS NULL OR shank_mm BETWEEN 150 AND 700),
    notes       TEXT CHECK (notes IS NULL OR length(notes) <= 10000),
    created_at  TEXT NOT NULL,
    updated_at  TEXT NOT NULL,
    version     INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    deleted_at  TEXT,
    UNIQUE (id, clinic_id),
    FOREIGN KEY (patient_id, clinic_id) REFERENCES patients (id, clinic_id)
) STRICT;

CREATE INDEX sessions_list ON sessions (patient_id);

CREATE TABLE recordings (
    id          TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id   TEXT NOT NULL REFERENCES clinics (id),
    session_id  TEXT NOT NULL,
    file_name   TEXT NOT NULL CHECK (length(file_name) BETWEEN 1 AND 255),
    content     BLOB NOT NULL,
    size_bytes  INTEGER NOT NULL CHECK (size_bytes = length(content)),
    sha256      TEXT NOT NULL CHECK (length(sha256) = 64 AND sha256 NOT GLOB '*[^0-9a-f]*'),
    -- The import and analysis options as given (query parameters), JSON.
    options     TEXT NOT NULL CHECK (json_valid(options)),
    -- What `exofit analyze --json` prints for the same bytes and options.
    analysis    TEXT NOT NULL CHECK (json_valid(analysis)),
    created_at  TEXT NOT NULL,
    updated_at  TEXT NOT NULL,
    version     INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    deleted_at  TEXT,
    UNIQUE (id, clinic_id),
    FOREIGN KEY (session_id, clinic_id) REFERENCES sessions (id, clinic_id)
) STRICT;

-- The same bytes twice in one session are one recording.
CREATE UNIQUE INDEX recordings_content ON recordings (session_id, sha256) WHERE deleted_at IS NULL;
CREATE INDEX recordings_list ON recordings (session_id);

CREATE TABLE profiles (
    id          TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id   TEXT NOT NULL REFERENCES clinics (id),
    name        TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 200),
    -- The device profile (kinematics::fit::DeviceProfile), JSON.
    profile     TEXT NOT NULL CHECK (json_valid(profile)),
    created_at  TEXT NOT NULL,
    updated_at  TEXT NOT NULL,
    version     INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    deleted_at  TEXT,
    UNIQUE (id, clinic_id)
) STRICT;

CREATE UNIQUE INDEX profiles_name ON profiles (clinic_id, name) WHERE deleted_at IS NULL;

CREATE TABLE fits (
    id            TEXT PRIMARY KEY NOT NULL CHECK (length(id) = 36),
    clinic_id     TEXT NOT NULL REFERENCES clinics (id),
    recording_id  TEXT NOT NULL,
    -- The fit request as given, and the measurements and profile it resolved to, JSON.
    request       TEXT NOT NULL CHECK (json_valid(request)),
    -- What `exofit fit --json` prints for the same inputs.
    result        TEXT NOT NULL CHECK (json_valid(result)),
    created_at    TEXT NOT NULL,
    updated_at    TEXT NOT NULL,
    version       INTEGER NOT NULL DEFAULT 1 CHECK (version >= 1),
    deleted_at    TEXT,
    UNIQUE (id, clinic_id),
    FOREIGN KEY (recording_id, clinic_id) REFERENCES recordings (id, clinic_id)
) STRICT;

CREATE INDEX fits_list ON fits (recording_id);
