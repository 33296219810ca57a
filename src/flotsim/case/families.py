"""Generated families of built-in cases: the flume tests of Xiong, Mahaffey & Liang (2018).

Table 2 of the paper lists six tests (upstream level 0.2 / 0.3 / 0.4 m behind the gate at
x = 5.5 m, downstream level 0 or 0.1 m) and the logs of Table 1 used in each, 18 combinations
in all.  Each becomes ``xiong2018-case<k>-D<j>`` (1D flume, 1 cm cells) and
``xiong2018-case<k>-D<j>-2d`` (the full 35.5 m x 1 m flume in plan view, 2.5 cm cells).

The paper does not give everything a run needs; the values chosen here are assumptions,
written as comments into every generated case file:

* wood density 600 kg/m^3 (air-dried pine, within the 500-700 of common woods);
* beta = 1 (the depth-averaged velocity acts on the logs);
* logs lying across the flume (heading 90 degrees), centred at x = 6.25 m, y = 0.5 m;
* Manning n = 0.01 s/m^(1/3) (painted steel bed and glass walls);
* five gauges G1-G5 at x = 6.5, 7.5, 8.5, 9.5, 10.5 m on the centre line (the paper's wave
  gauges have no published coordinates);
* the gate is removed instantly at t = 0 (the paper: < 0.15 s); the far end is open;
* the run ends at 8 s (the longest screenshot series of the paper's Fig. 3).
"""

from __future__ import annotations

#: the logs of Table 1: name -> (colour, length m, radius m)
DEBRIS: dict[str, tuple[str, float, float]] = {
    "D1": ("green", 0.12, 0.01),
    "D2": ("white", 0.10, 0.02),
    "D3": ("red", 0.20, 0.02),
    "D4": ("nude", 0.40, 0.02),
}

#: the tests of Table 2: case number -> (upstream level m, downstream level m, logs)
CASES: dict[int, tuple[float, float, tuple[str, ...]]] = {
    1: (0.2, 0.0, ("D2", "D3", "D4")),
    2: (0.2, 0.1, ("D1", "D2", "D3", "D4")),
    3: (0.3, 0.0, ("D2", "D3", "D4")),
    4: (0.3, 0.1, ("D1", "D2", "D3", "D4")),
    5: (0.4, 0.0, ("D2", "D3")),
    6: (0.4, 0.1, ("D2", "D3")),
}

GATE_X = 5.5  # m
DEBRIS_X = 6.25  # m, 0.75 m downstream of the gate
FLUME_LENGTH = 35.5  # m
FLUME_WIDTH = 1.0  # m
WOOD_DENSITY = 600.0  # kg/m^3, assumed
GAUGES_X = (6.5, 7.5, 8.5, 9.5, 10.5)  # m, assumed
END_TIME = 8.0  # s


def _f(value: float) -> str:
    """A float as TOML text (always with a decimal point)."""
    return repr(float(value))


def case_name(case: int, debris: str, two_d: bool = False) -> str:
    """Built-in name of a flume test, e.g. ``xiong2018-case1-D2`` (``-2d`` for plan view)."""
    return f"xiong2018-case{case}-{debris}" + ("-2d" if two_d else "")


def xiong_case(case: int, debris: str, two_d: bool = False) -> str:
    """TOML text of one flume test of Xiong et al. (2018).

    Parameters
    ----------
    case : int
        Test number of Table 2 (1-6).
    debris : str
        Log of Table 1 (``D1`` ... ``D4``) used in that test.
    two_d : bool
        Plan-view 2D run (2.5 cm cells) instead of the 1D flume (1 cm cells).
    """
    up, down, logs = CASES[case]
    if debris not in logs:
        raise KeyError(f"test {case} of Xiong et al. (2018) did not use {debris}")
    colour, length, radius = DEBRIS[debris]
    name = case_name(case, debris, two_d)
    bed = "dry bed" if down == 0.0 else f"{down:g} m downstream"
    dims = "2D" if two_d else "1D"
    lines = [
        f'name = "{name}"',
        f'description = "Xiong et al. (2018) flume test {case} with log {debris} ({dims}): '
        f'{up:g} m behind the gate, {bed}"',
        "",
        "# Flume experiment of Xiong, Mahaffey & Liang (2018), 'Simulation of floating debris in",
        "# violent shallow flows', Tables 1-2: a 35.5 m x 1 m flume, a gate at x = 5.5 m removed",
        f"# at t = 0, {up:g} m of water upstream and {down:g} m downstream, and a cylindrical",
        f"# wooden log ({debris}, {colour}, L = {length:g} m, R = {radius:g} m) starting 0.75 m "
        "downstream of the gate.",
        "# ASSUMPTIONS (not given in the paper): wood density, beta, the log lying across the",
        "# flume, Manning n, the gauge positions, an instantaneous gate and an open far end.",
        "",
        "[time]",
        f"end = {_f(END_TIME)}            # s (the longest screenshot series of the paper's "
        "Fig. 3)",
        "output_interval = 0.5   # s",
        "gauge_interval = 0.02   # s (the 50 frames/s of the experiment's video)",
        "",
        "[grid]",
        f"x = [0.0, {_f(FLUME_LENGTH)}]",
    ]
    if two_d:
        lines += [f"y = [0.0, {_f(FLUME_WIDTH)}]", "cell_size = 0.025       # m"]
    else:
        lines += ["cell_size = 0.01        # m; no y: a 1D flume run",
                  f"width = {_f(FLUME_WIDTH)}           # m, flume width (spreads the log's "
                  "counter-force)"]
    lines += [
        "",
        "[physics]",
        "gravity = 9.81",
        "manning = 0.01          # s/m^(1/3), ASSUMED: painted steel bed, glass walls",
        'limiter = "minmod"',
        "",
        "[bed]",
        "elevation = 0.0",
        "",
        "[[initial]]",
        f"x = [0.0, {_f(GATE_X)}]          # reservoir behind the gate",
        f"level = {_f(up)}",
    ]
    if down > 0.0:
        lines += ["", "[[initial]]", f"x = [{_f(GATE_X)}, {_f(FLUME_LENGTH)}]",
                  f"level = {_f(down)}"]
    lines += [
        "",
        "[boundaries]",
        'west = "wall"',
        'east = "open"           # ASSUMED: free outfall at the flume end',
    ]
    if two_d:
        lines += ['south = "wall"', 'north = "wall"']
    for k, gx in enumerate(GAUGES_X):
        lines += ["", "[[gauges]]", f'name = "G{k + 1}"' + (
            "            # ASSUMED positions: the paper gives none" if k == 0 else ""),
                  f"x = {_f(gx)}"]
        if two_d:
            lines.append("y = 0.5")
    lines += [
        "",
        "[debris_model]",
        "beta = 1.0              # ASSUMED: depth-averaged velocity on the log",
        'force_model = "pressure"   # Eqs. 5-6',
        "restitution = 0.5",
        "friction = 0.4",
        "bed_friction = 0.5      # ASSUMED: wet wood on painted steel",
        "two_way = true",
        "",
        "[[debris]]",
        f'name = "{debris}"',
        'shape = "cylinder"',
        f"length = {_f(length)}           # m (Table 1)",
        f"radius = {_f(radius)}           # m (Table 1)",
        f"density = {_f(WOOD_DENSITY)}         # kg/m^3, ASSUMED (wood, 500-700)",
        f"x = {_f(DEBRIS_X)}               # m, 0.75 m downstream of the gate",
    ]
    if two_d:
        lines.append("y = 0.5                 # m, centre line")
    lines += ["heading = 90.0          # degrees, ASSUMED: log lying across the flume", ""]
    return "\n".join(lines)


def generated_cases() -> dict[str, str]:
    """Name -> TOML text of every generated built-in case (18 tests, 1D and 2D)."""
    out = {}
    for case, (_, _, logs) in CASES.items():
        for debris in logs:
            for two_d in (False, True):
                out[case_name(case, debris, two_d)] = xiong_case(case, debris, two_d)
    return out
