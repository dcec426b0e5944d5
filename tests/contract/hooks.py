"""schemathesis hooks for tests/contract/run (loaded with SCHEMATHESIS_HOOKS=hooks).

Idempotency-Key: schemathesis draws header values from a small space (short strings, the
document's example), so unrelated creates share a key, and the service rightly answers the
second 422 (the key was used for another request). A client makes a new key for each new
request: each valid generated key is replaced by a fresh UUID, so the creates are tested as
clients send them. Invalid keys are left as generated (negative tests expect their 400). The
replay itself is covered by tests/api/idempotency.rs.
"""

import re
import uuid

import schemathesis

VALID_KEY = re.compile(r"^[\x20-\x7e]*[\x21-\x7e][\x20-\x7e]*$")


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
