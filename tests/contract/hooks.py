"""schemathesis hooks for tests/contract/run (loaded with SCHEMATHESIS_HOOKS=hooks).

Idempotency-Key: schemathesis draws header values from a small space (short strings, the
document's example), so unrelated creates share a key, and the service rightly answers the
second 422 (the key was used for another request). A client makes a new key for each new
request: each valid generated key is replaced by a fresh UUID, so the creates are tested as
clients send them. Invalid keys are left as generated (negative tests expect their 400). The
replay itself is covered by tests/api/idempotency.rs.

The run's own token: schemathesis follows links from the token list to the token operations,
and an admin may revoke any token of the clinic, the run's own too; after that every request
would answer 401 and the rest of the run would test nothing. A change or deletion naming the
run's token (CONTRACT_TOKEN_ID, set by tests/contract/run) is sent for an unknown id instead
(404, as any unknown id). Revocation itself is covered by tests/api/.
"""

import os
import re
import uuid

import schemathesis

VALID_KEY = re.compile(r"^[\x20-\x7e]*[\x21-\x7e][\x20-\x7e]*$")
OWN_TOKEN_ID = os.environ.get("CONTRACT_TOKEN_ID")


@schemathesis.hook
def before_call(context, case, kwargs):
    headers = case.headers or {}
    for name, value in list(headers.items()):
        if (
            name.lower() == "idempotency-key"
            and isinstance(value, str)
            and len(value) <= 255
            and VALID_KEY.match(value)
        ):
            headers[name] = str(uuid.uuid4())
    parameters = case.path_parameters or {}
    if (
        OWN_TOKEN_ID
        and case.method.upper() not in ("GET", "HEAD")
        and parameters.get("token_id") == OWN_TOKEN_ID
    ):
        parameters["token_id"] = str(uuid.uuid4())
