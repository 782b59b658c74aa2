#!/usr/bin/env python3
"""Linear stability of the paper's HALE wing about its deformed equilibrium at the fixed angles
of attack of Fig. 10 (docs/paper.md, "Beyond the paper: linear stability at fixed angles").

For each angle: `nansi flutter --json` at the paper's speed, 12.192 m/s (every tracked mode's
frequency and damping about the static aeroelastic equilibrium at that angle), and a speed
sweep at that angle (the lowest flutter onset). The case is cases/hale-flutter.toml on the
lattice of Fig. 10 (scripts/paper.sh): uniform strips, gravity along -z of the wing frame
(level_flight = false), a wake as long as Fig. 10's 100 rows of one chordwise panel.

Usage: scripts/hale_stability.py [WAKE_CHORDS [NANSI]] > table.md   (WAKE_CHORDS: the linear
wake's length in chords, default 25 = Fig. 10's 100 rows; NANSI: the binary, default
target/release/nansi or $CARGO_TARGET_DIR/release/nansi). Python 3 standard library only.
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

ALPHAS_DEG = [4, 6, 8, 10, 12, 14, 16]
PAPER_SPEED_M_S = 12.192
SWEEP = "6:20:1"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def binary():
    if len(sys.argv) > 2:
        return sys.argv[2]
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    return os.path.join(target, "release", "nansi")


def wake_chords():
    return float(sys.argv[1]) if len(sys.argv) > 1 else 25.0


def case_text(alpha_deg):
    text = open(os.path.join(ROOT, "cases", "hale-flutter.toml")).read()
    subs = [
        (r'^spacing = .*$', 'spacing = "uniform"'),
        (r'^alpha_deg = .*$', f"alpha_deg = {alpha_deg}"),
        (r'^level_flight = .*$', "level_flight = false"),
        (r"^modes = .*$", "modes = 4"),
        # Fig. 10's free wake: 100 rows of U dt = one chordwise panel (4 per chord).
        (r'^wake_chords = .*$', f"wake_chords = {wake_chords()}"),
    ]
    for pattern, value in subs:
        text, n = re.subn(pattern, value, text, flags=re.M)
        if n != 1:
            sys.exit(f"hale-flutter.toml: expected one line matching {pattern}")
    return text


def flutter(nansi, path, speeds):
    run = subprocess.run([nansi, "flutter", path, "--speeds", speeds, "--json"],
                         capture_output=True, text=True)
    if not run.stdout.strip():
        sys.exit(f"nansi flutter {path} --speeds {speeds} failed: {run.stderr.strip()}")
    return json.loads(run.stdout)


def least_damped(result, k):
    """(mode index, growth rate 1/s, frequency rad/s, damping ratio) of the least-damped mode."""
    best = None
    for j, m in enumerate(result["modes"]):
        w, z = m["frequency_rad_s"][k], m["damping_ratio"][k]
        if w is None:
            continue
        # s = -z |s| + i w, |s| = w / sqrt(1 - z^2); a real root (z = +-1) has w = 0.
        growth = -z * w / math.sqrt(1 - z * z) if abs(z) < 1 else None
        if growth is None:
            continue
        if best is None or growth > best[1]:
            best = (j, growth, w, z)
    return best


def main():
    nansi = binary()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for a in ALPHAS_DEG:
            path = os.path.join(tmp, f"hale_{a}.toml")
            with open(path, "w") as f:
                f.write(case_text(a))
            point = flutter(nansi, path, f"{PAPER_SPEED_M_S}:{PAPER_SPEED_M_S}:1")
            sweep = flutter(nansi, path, SWEEP)
            rows.append((a, point, sweep))
    print(f"| α | least-damped mode at {PAPER_SPEED_M_S} m/s: ω [rad/s], ζ | its vacuum ω [rad/s] |"
          f" modes at {PAPER_SPEED_M_S} m/s (ω rad/s / ζ) | lowest flutter onset, {SWEEP} m/s |"
          " failed speeds |")
    print("|---|---|---|---|---|---|")
    for a, point, sweep in rows:
        if point["failures"]:
            at = "failed: " + point["failures"][0]["reason"]
            vac, modes = "", ""
        else:
            j, g, w, z = least_damped(point, 0)
            at = f"{w:.3f}, {z:+.4f}"
            vac = f"{point['modes'][j]['vacuum_frequency_rad_s']:.3f}"
            modes = "; ".join(f"{m['frequency_rad_s'][0]:.2f} / {m['damping_ratio'][0]:+.3f}"
                              for m in point["modes"])
        onset = next((c for c in sweep["crossings"] if c["onset"] and c["kind"] == "flutter"),
                     None)
        fl = (f"{onset['speed_m_s']:.2f} m/s at {onset['frequency_rad_s']:.3f} rad/s"
              if onset else "none")
        failed = ", ".join(f"{f['speed_m_s']:g}" for f in sweep["failures"]) or "none"
        print(f"| {a}° | {at} | {vac} | {modes} | {fl} | {failed} |")


if __name__ == "__main__":
    main()
