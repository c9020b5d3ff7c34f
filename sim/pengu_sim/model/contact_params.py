"""The contact parameter file of `pengu sim fit --params contact` as a model variant.

The fit writes μ with its interval and, with ``--contact-params``, a χ² profile
of each other contact parameter at the fitted μ (pengu_sim.sysid.contact). As a
model variant (`pengu sim run/sweep --variant contact_params.json`) the file
sets the parameters its profiles DETERMINED, at their best points; a parameter
not determined keeps the model's value, and μ stays the sweep's axis
(``--mu``), so the file's μ is reported, not applied.
"""
from __future__ import annotations

import json
import math

from pengu.errors import InvalidValue

FILE_KIND = "pengu-contact-params"
#: profiled parameter -> the Variant field it sets (pengu_sim.model.variants.Variant)
VARIANT_FIELDS = {
    "timeconst": "contact_timeconst_s",
    "dampratio": "contact_dampratio",
    "torsional": "torsional_patch_m",
    "solimp": "contact_solimp_width_m",
}


def is_contact_file(text: str) -> bool:
    """Whether a parameter file's text is a contact fit (by its "kind")."""
    try:
        d = json.loads(text)
    except ValueError:
        return False
    return isinstance(d, dict) and d.get("kind") == FILE_KIND


def variant_fields(text: str, what: str) -> tuple[dict, str]:
    """The Variant fields a contact file sets (its determined profiles' best points) and a one-line
    account of what it sets and leaves; every problem is one InvalidValue line naming ``what``."""
    try:
        d = json.loads(text)
    except ValueError as exc:
        raise InvalidValue(f"{what}: not JSON ({exc})") from None
    if not isinstance(d, dict) or d.get("kind") != FILE_KIND:
        raise InvalidValue(f"{what} is not a contact parameter file (kind {FILE_KIND!r} expected)")
    profiles = d.get("profiles", {})
    if not isinstance(profiles, dict):
        raise InvalidValue(f"{what}: 'profiles' must be an object of parameter -> profile")
    fields, said = {}, []
    for name, prof in profiles.items():
        if name not in VARIANT_FIELDS:
            raise InvalidValue(f"{what}: profile {name!r}: one of {', '.join(VARIANT_FIELDS)}")
        if not isinstance(prof, dict) or not isinstance(prof.get("determined"), bool):
            raise InvalidValue(f"{what}: profile {name!r} lacks its 'determined' flag")
        if not prof["determined"]:
            said.append(f"{name} not determined (model's value kept)")
            continue
        best = prof.get("best")
        if not isinstance(best, (int, float)) or not math.isfinite(best) or best <= 0:
            raise InvalidValue(f"{what}: profile {name!r}: best {best!r} must be a positive number")
        fields[VARIANT_FIELDS[name]] = float(best)
        said.append(f"{name} {float(best):.4g}")
    mu = d.get("mu")
    mu_text = f"mu {mu:.4g} is the sweep's --mu, not applied" if isinstance(mu, (int, float)) else "no mu"
    return fields, "; ".join(said + [mu_text])
