"""JSON output of the Python peers."""
import math


def clean(v):
    """JSON has no NaN: write null (the undamped blade is NaN when the baseline is off)."""
    if isinstance(v, float) and math.isnan(v):
        return None
    if isinstance(v, list):
        return [clean(x) for x in v]
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items()}
    return v
