"""The DYR files of the exciter / stabiliser comparisons with ANDES: Kundur's two-area
system (kundur.raw and kundur.dyr as zigrid ships them) with the EXDC2 records
replaced by the exciter data of ANDES 2.0.0's own Kundur cases
(andes/cases/kundur/kundur_sexs.xlsx, kundur_exst1.xlsx, kundur_esst3a.xlsx,
kundur_ieeest.xlsx: every unit the same data, transcribed here), so that both tools
read the same PSS/E files. ``esst1a``: IEEE ST1A data of our own choosing on every unit
(see EXCITERS), in the PSS/E CON order. Shared by make_andes_exciters.py (ANDES) and
tests/machines/test_exciters.py (zigrid); ``write_all()`` writes the files beside
this module.
"""

from __future__ import annotations

import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))
GRIDS = os.path.join(HERE, "..", "..", "..", "zigrid_cli", "data", "configs", "grids")
RAW = os.path.join(GRIDS, "kundur.raw")
DYR_IN = os.path.join(GRIDS, "kundur.dyr")

#: PSS/E CONs of each exciter, from the ANDES xlsx cases (the same for G1..G4)
EXCITERS = {
    # TA/TB TB K TE EMIN EMAX
    "sexs": ("SEXS", [0.4, 5.0, 20.0, 0.83, 0.0, 5.0]),
    # TR VIMAX VIMIN TC TB KA TA VRMAX VRMIN KC KF TF
    "exst1": ("EXST1", [0.02, 0.2, 0.0, 1.0, 1.0, 50.0, 0.05, 8.0, -3.0, 0.2, 0.1, 1.0]),
    # TR VIMAX VIMIN KM TC TB KA TA VRMAX VRMIN KG KP KI VBMAX KC XL VGMAX THETAP TM VMMAX VMMIN
    "esst3a": ("ESST3A", [0.01, 0.8, -0.1, 500.0, 3.0, 15.0, 20.0, 0.1, 8.0, 0.0, 1.0, 4.0, 0.1, 18.0, 0.1, 0.01,
                          4.0, 0.0, 0.1, 1.0, 0.1]),
    # kundur.dyr's own EXDC2 data as IEEEX1 (the limits times V_t, no speed multiplier)
    "ieeex1": ("IEEEX1", None),
    # not from ANDES (no ESST1A Kundur case ships with it; its ieee14_esst1a.xlsx leaves every value
    # to the model defaults): the IEC 61970-302 (CIM ExcIEEEST1A) typical IEEE 421.5 ST1A data
    # KA 190, TC 1, TB 10, TC1 = TB1 = 0, VAMAX/VAMIN +-14.5, VRMAX 7.8, VRMIN -6.7, KC 0.08, TF 1,
    # with TR = TA = 0.02 (not 0), VIMAX/VIMIN +-10 (not +-999), KF 0.05 (not 0: with KF = 0 the
    # inter-area swing grows), and the field current limiter on, KLR 2, ILR 1.92 (typical 0, 0):
    # engaged on G2, G3 from the start (XadIfd0 2.02, 2.03), on G1 (1.897) on and off during the
    # swings after the event, never on G4 (1.851). PSS/E record order (ESST1A_NAMES), ICONs first.
    # UEL VOS TR VIMAX VIMIN TC TB TC1 TB1 KA TA VAMAX VAMIN VRMAX VRMIN KC KF TF KLR ILR
    "esst1a": ("ESST1A", [1, 1, 0.02, 10.0, -10.0, 1.0, 10.0, 0.0, 0.0, 190.0, 0.02, 14.5, -14.5, 7.8, -6.7,
                          0.08, 0.05, 1.0, 2.0, 1.92]),
}
#: the PSS/E ESST1A record after BUS 'ESST1A' ID: ICON(M), ICON(M+1), CON(J) .. CON(J+17).
#: ANDES 2.0.0's DYR reader (andes/io/psse-dyr.yaml) takes another CON order, so
#: make_andes_exciters.py hands ANDES a re-ordered copy and checks every value by name.
ESST1A_NAMES = ("UEL", "VOS", "TR", "VIMAX", "VIMIN", "TC", "TB", "TC1", "TB1", "KA", "TA", "VAMAX", "VAMIN",
                "VRMAX", "VRMIN", "KC", "KF", "TF", "KLR", "ILR")
#: kundur_ieeest.xlsx: EXDC2 on every unit, IEEEST on G1 (MODE 1, every A and T 1, KS 1)
IEEEST = [1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1.0, 0.2, -0.2, 1.2, 0.8]
#: ``ieeest_v``: the same stabiliser with input code 5 (the bus voltage) instead of 1
IEEEST_INPUT = {"ieeest": 1, "ieeest_v": 5}
CASES = ("sexs", "exst1", "esst3a", "ieeex1", "ieeest", "ieeest_v", "esst1a")


def records(text):
    """The '/'-terminated records of a DYR text: (bus, model, id, values)."""
    out = []
    for rec in text.split("/"):
        m = re.match(r"\s*(\d+)\s*,?\s*'([^']*)'\s*,?\s*(\S+)(.*)", rec, re.S)
        if m:
            out.append((int(m[1]), m[2].strip(), m[3].strip("'"), [float(x) for x in m[4].replace(",", " ").split()]))
    return out


def dyr_text(case: str) -> str:
    lines = []
    for bus, model, ident, v in records(open(DYR_IN).read()):
        if model == "EXDC2" and case in EXCITERS:
            model, new = EXCITERS[case]
            v = v if new is None else new
        lines.append(f"{bus} '{model}' {ident} " + " ".join(f"{x:.10g}" for x in v) + " /")
        if model == "EXDC2" and case in IEEEST_INPUT and bus == 1:
            pss = [IEEEST_INPUT[case]] + IEEEST[1:]
            lines.append(f"{bus} 'IEEEST' {ident} " + " ".join(f"{x:.10g}" for x in pss) + " /")
    return "\n".join(lines) + "\n"


def dyr_path(case: str) -> str:
    return os.path.join(HERE, f"kundur_{case}.dyr")


def write_all() -> None:
    for case in CASES:
        with open(dyr_path(case), "w") as fh:
            fh.write(dyr_text(case))


if __name__ == "__main__":
    write_all()
