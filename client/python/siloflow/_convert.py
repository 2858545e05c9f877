"""Messages of the siloflow API as plain Python values: dicts, lists, ints, floats, strings.

Every field of a message is present in its dict (so that rows line up as table columns); a field
the server left unset (an optional fit that could not be made) is None. Enums become their short
lower-case names ("succeeded", not JOB_STATE_SUCCEEDED).
"""

from google.protobuf.descriptor import FieldDescriptor


def _enum_name(field, number):
    full = field.enum_type.values_by_number[number].name
    prefix = "".join("_" + c if c.isupper() else c for c in field.enum_type.name).upper().lstrip("_")
    return full[len(prefix) + 1:].lower() if full.startswith(prefix + "_") else full.lower()


def _has_presence(message, field):
    if field.label == FieldDescriptor.LABEL_REPEATED:
        return False
    try:
        message.HasField(field.name)
        return True
    except ValueError:
        return False


def _value(field, value):
    if field.type == FieldDescriptor.TYPE_MESSAGE:
        return to_dict(value)
    if field.type == FieldDescriptor.TYPE_ENUM:
        return _enum_name(field, value)
    return value


def to_dict(message, only_set=False):
    """A message as a dict. only_set: leave out optional fields that were not set (for specs)."""
    out = {}
    for field in message.DESCRIPTOR.fields:
        value = getattr(message, field.name)
        if field.label == FieldDescriptor.LABEL_REPEATED:
            out[field.name] = [_value(field, v) for v in value]
        elif _has_presence(message, field) and not message.HasField(field.name):
            if not only_set:
                out[field.name] = None
        else:
            out[field.name] = _value(field, value)
    return out


def event_to_dict(event):
    """A JobEvent as {"kind": state|progress|block|result, "job_id", "sequence", <kind>: {...}}."""
    kind = event.WhichOneof("event")
    out = {"kind": kind, "job_id": event.job_id, "sequence": event.sequence}
    payload = getattr(event, kind) if kind else None
    if kind == "state":
        out["job"] = job_to_dict(payload)
        out["state"] = out["job"]["state"]
    elif payload is not None:
        out[kind] = to_dict(payload)
    return out


def job_to_dict(job):
    out = to_dict(job)
    out["spec"] = to_dict(job.spec, only_set=True)
    return out
