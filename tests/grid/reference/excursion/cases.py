"""The two classical-machine cases of this folder, shared by the ANDES script
(``make_andes_classical.py``) and the independent phasor reference
(``make_phasor_reference.py``); plain Python, no ANDES or zigrid import.

Every unit is the classical model (GENCLS: constant EMF behind X'd, no exciter,
governor or stabiliser, D = 0, R_a = 0); loads are constant impedance at the
power-flow voltage; the mechanical torque is constant.
"""

F_N = 60.0
S_BASE = 100.0
T_EVENT = 1.0
H_STEP = 1.0 / 600.0  # ANDES's fixed step (trapezoidal rule), as the other references

CASES = {
    # Kundur's two-area system (zigrid's kundur.raw, ANDES's kundur/kundur.raw):
    # GENCLS with the GENROU data's H and X'd (0.3 pu on 900 MVA), G4 tripped at 1 s.
    'kundur_trip_g4': dict(
        grid='kundur', t_end=6.0, units={1: 6.5, 2: 6.5, 3: 6.175, 4: 6.175},  # H (s) on 900 MVA
        xd1={1: 0.3, 2: 0.3, 3: 0.3, 4: 0.3}, sn=900.0, trip=4, open_lines=(),
        islands={'all': (1, 2, 3)},  # after the event; before it all four
        csv_buses=(7, 8, 9)),
    # IEEE 9-bus (configs/grids/ieee9.yaml, the data of tests/machines/reference/
    # make_andes_ieee9.py): GENCLS with its H and X'd (system base), lines 5-7 and 6-9
    # opened at 1 s (the islanding of docs/validation.md 3b).
    'ieee9_islanding': dict(
        grid='ieee9', t_end=3.0, units={1: 23.64, 2: 6.40, 3: 3.01},  # H (s) on 100 MVA
        xd1={1: 0.0608, 2: 0.1198, 3: 0.1813}, sn=100.0, trip=None, open_lines=((5, 7), (6, 9)),
        islands={'G1': (1,), 'G2+G3': (2, 3)},
        csv_buses=(5, 8)),
}


def h_sys(case):
    """H of each unit on the system base (s)."""
    c = CASES[case]
    return {g: h * c['sn'] / S_BASE for g, h in c['units'].items()}


def island_columns(case):
    return list(CASES[case]['islands'])
