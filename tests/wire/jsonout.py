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


def excitation_amplitude(parameters_yaml):
    """excitation.amplitude from the parameters YAML an `events` message carries."""
    import re
    m = re.search(r"^    excitation:\n(?:      .*\n)*?      amplitude: ([^ #]+)", parameters_yaml, re.M)
    return float(m.group(1)) if m else None


def throttled_count(lines, prefix, key):
    """How many lines starting with `prefix` the node wrote, counting the ones its throttling
    (blade_dynamics::node::log) suppressed under `key` (e.g. "rejected disc_speed_cmd")."""
    import re
    n = 0
    for line in lines:
        if line.startswith(prefix):
            m = re.search(r" \((\d+) similar messages? suppressed\)$", line)
            n += 1 + (int(m.group(1)) if m else 0)
        m = re.match(r"(\d+) more `" + re.escape(key) + r"` messages? suppressed", line)
        if m:
            n += int(m.group(1))
    return n
