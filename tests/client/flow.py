"""The clinic's flow through a client generated from the committed OpenAPI document.

Run by tests/client/run with the generated package on PYTHONPATH:

    python flow.py URL TOKEN CORPUS_DIR FILE

Creates a patient and a session, uploads a real recording (a Vicon Nexus C3D of the corpus),
fits it, reads the fit back and exports its curves, each through the generated functions and
models only: no hand-written request. The figures are checked against the corpus's truth
(derived without exofit) and against each other. Exits non-zero, naming the step, on any
difference.
"""

import csv
import io
import json
import math
import sys
import uuid

from exofit_client import AuthenticatedClient
from exofit_client.api.fits import create_fit, get_fit, get_fit_curves_csv
from exofit_client.api.patients import create_patient, get_patient
from exofit_client.api.recordings import upload_recording
from exofit_client.api.sessions import create_session
from exofit_client.models import FitBody, NewPatient, NewSession, SideChoice
from exofit_client.types import File

import datetime


def expect(condition, step, detail):
    if not condition:
        print(f"client: {step}: {detail}", file=sys.stderr)
        sys.exit(1)


def answered(response, status, step):
    expect(
        response.status_code == status,
        step,
        f"expected {status}, got {response.status_code}: {response.content[:500]!r}",
    )
    return response.parsed


def main():
    url, token, corpus, name = sys.argv[1:5]
    files = json.load(open(f"{corpus}/truth.json"))["files"]
    truth = next(f["expect"] for f in files if f["file"] == name)
    recording_path = f"{corpus}/{name}"
    client = AuthenticatedClient(base_url=url, token=token, raise_on_unexpected_status=True)

    identifier = f"CLIENT-{uuid.uuid4().hex[:8]}"
    patient = answered(
        create_patient.sync_detailed(
            client=client,
            body=NewPatient(identifier=identifier, birth_year=1970, height_m=1.78, mass_kg=74.0),
            idempotency_key=str(uuid.uuid4()),
        ),
        201,
        "create the patient",
    )
    expect(patient.identifier == identifier, "create the patient", patient.to_dict())
    again = answered(get_patient.sync_detailed(patient.id, client=client), 200, "read the patient")
    expect(again.to_dict() == patient.to_dict(), "read the patient", again.to_dict())

    session = answered(
        create_session.sync_detailed(
            patient.id,
            client=client,
            body=NewSession(date=datetime.date(2026, 12, 22), thigh_mm=430.0, shank_mm=420.0),
        ),
        201,
        "create the session",
    )

    with open(recording_path, "rb") as f:
        content = f.read()
    recording = answered(
        upload_recording.sync_detailed(
            session.id,
            client=client,
            body=File(payload=io.BytesIO(content), file_name=name.rsplit("/", 1)[-1]),
        ),
        201,
        "upload the recording",
    )
    analysis = recording.analysis.to_dict()
    cadence = analysis["cadence_steps_per_min"]
    expected = truth["cadence_steps_per_min"]
    expect(
        abs(cadence - expected) <= 0.02 * expected,
        "upload the recording",
        f"cadence {cadence} steps/min, the truth {expected}",
    )

    fit = answered(
        create_fit.sync_detailed(
            recording.id, client=client, body=FitBody(side=SideChoice.LEFT, seed=1)
        ),
        201,
        "fit the recording",
    )
    read = answered(get_fit.sync_detailed(fit.id, client=client), 200, "read the fit")
    expect(read.to_dict() == fit.to_dict(), "read the fit", "differs from the created one")
    legs = read.to_dict()["result"]["fit"]["legs"]
    expect(len(legs) == 1 and legs[0]["side"] == "left", "read the fit", legs)
    leg = legs[0]
    for joint in ("hip", "knee"):
        rmse = leg["rmse_deg"][joint]
        expect(math.isfinite(rmse) and 0 <= rmse < 60, "read the fit", f"{joint} RMSE {rmse}")

    text = answered(
        get_fit_curves_csv.sync_detailed(fit.id, client=client), 200, "export the curves"
    )
    rows = list(csv.DictReader(io.StringIO(text)))
    expect(len(rows) == 101, "export the curves", f"{len(rows)} rows, not 101")
    for curve, kind in (("predicted_cycle", "device"), ("target_cycle", "recorded")):
        for joint in ("hip", "knee"):
            column = f"{joint}_flexion_left_{kind}_deg"
            expect(column in rows[0], "export the curves", f"no {column} in {list(rows[0])}")
            values = leg[curve][f"{joint}_flexion_deg"]
            worst = max(abs(float(r[column]) - v) for r, v in zip(rows, values))
            expect(worst < 1e-3, "export the curves", f"{column} differs by {worst} degrees")
    print(
        f"client: patient {patient.id}, session {session.id}, recording {recording.id} "
        f"({cadence:.1f} steps/min, truth {expected}), fit {fit.id} (RMSE hip "
        f"{leg['rmse_deg']['hip']:.1f}, knee {leg['rmse_deg']['knee']:.1f} degrees), "
        f"{len(rows)} curve rows: the flow works through the generated client"
    )


main()
