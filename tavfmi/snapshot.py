"""FMU states as JSON-friendly values: taking one, decoding serialized bytes, restoring one.

pythonfmu and pythonfmu3 serialize a state as the JSON of what the slave's _get_fmu_state
returns, and turn any exception in the state calls into a fatal error (the instance released).
So a state is a plain dict of JSON values, the decoding of bytes never raises (bytes that are
not a state become a marker) and a restore that fails puts the previous state back and says
why. Standard library only.
"""

import json

#: the key of the marker that decode() returns for bytes that are not a state
NOT_A_STATE = "not_a_state"


def snapshot(state):
    """A copy of ``state`` through JSON: an in-memory state then behaves exactly like one that
    was serialized and read back."""
    return json.loads(json.dumps(state))


def decode(data):
    """The state in serialized bytes; never raises: bytes that are not a JSON object give a
    marker that :func:`restore_or_refuse` refuses."""
    try:
        state = json.loads(bytes(data).decode("utf-8"))
    except Exception as e:
        return {NOT_A_STATE: f"{type(e).__name__}: {e}"}
    return state if isinstance(state, dict) else {NOT_A_STATE: "not a JSON object"}


def restore_or_refuse(current, restore, state, call, log_error):
    """Restore ``state`` with ``restore(state)``; if it does not decode or ``restore`` raises,
    put back ``current()`` (taken before), log why with ``log_error`` and return False.

    Never raises: an exception would be fatal to the instance."""
    saved = snapshot(current())
    try:
        if NOT_A_STATE in state:
            raise ValueError(f"the serialized state does not decode ({state[NOT_A_STATE]})")
        restore(snapshot(state))
        return True
    except Exception as e:
        restore(saved)
        log_error(f"{call} refused, state kept: {type(e).__name__}: {e}")
        return False
