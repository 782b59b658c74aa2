#!/usr/bin/env python3
"""Mesh and time-step convergence of the shipped examples' headline numbers.

Run by scripts/convergence.sh. Each study refines one example in one parameter at a time (or in
the chordwise panels and the step together where the step is tied to the panel length), runs the
analysis the example's documentation names, and compares the default with the finest mesh.
Every run is cached in out/convergence/results.json with its case, so a run is made once; the table goes to
docs/convergence.md.

Usage: scripts/convergence.py NANSI [STUDY...]   (no study: all)
"""

import json
import re
import os
import subprocess
import sys
import time
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "out", "convergence")
CACHE = os.path.join(OUT, "results.json")


def example(name):
    with open(os.path.join(ROOT, "cases", name + ".toml")) as f:
        return f.read()


def edited(text, edits):
    """Applies (old, new) text replacements; ("=key", value) sets every line `key = ...`."""
    for old, new in edits:
        if old.startswith("="):
            pattern = rf"^({re.escape(old[1:])}) = [^#\n]*"
            text, n = re.subn(pattern, rf"\g<1> = {new}   ", text, flags=re.M)
        else:
            n = text.count(old)
            text = text.replace(old, new)
        if n == 0:
            raise SystemExit(f"edit {old!r} does not match the example")
    return text


def gust_mesh(nc, ns, per_chord=None, wake="prescribed"):
    """The rigid Goland gust case at nc x ns panels and per_chord steps per chord (default: one
    step per chordwise panel), 30 chords of travel, with the wake model given."""
    k = per_chord or nc
    return [
        ("=chordwise_panels", nc),
        ("=spanwise_panels", ns),
        ("=dt_chords", 1.0 / k),
        ("=steps", 30 * k),
        ("=max_rows", 30 * k),
        ("=model", f'"{wake}"'),
    ]


def elements(old, counts):
    """Variants with the `elements = old` lines set to each count."""
    return [(f"{n} elements", [(f"elements = {old}", f"elements = {n}")]) for n in counts]


def panels(key, old, counts, label):
    """Variants with `key = old` set to each count; label(n) names them."""
    return [(label(n), [(f"{key} = {old}", f"{key} = {n}")]) for n in counts]


FREQ3 = ("third frequency [rad/s]", lambda j: j["frequencies_rad_s"][2])
TIP_UZ = ("tip uz [m]", lambda j: j["tip_displacement_m"][2])
PEAK_UZ = ("max tip uz [m]", lambda j: j["tip_uz_max_m"])
CL = ("steady CL", lambda j: j["CL"])
CL_STALL = ("steady CL (with stall)", lambda j: j["CL"])
RISE = ("flexible trim tip rise [m]", lambda j: j["tip_rise_m"])
PEAK_CL = ("peak CL (prescribed wake)", lambda j: j["CL_max"])
FLUTTER = ("flutter speed [m/s]", lambda j: j["flutter_speed_m_s"])

# (study, example, command, (headline label, headline(json)), [(variant label, edits)]); the
# last variant is the reference (the finest).
STUDIES = [
    ("goland-beam", "goland-beam", "modes", FREQ3, elements(32, (32, 64, 128))),
    ("hale-beam", "hale-beam", "static", TIP_UZ, [
        (f"{a} + {b} elements", [("elements = 16", f"elements = {a}"), ("elements = 8", f"elements = {b}")])
        for a, b in ((16, 8), (32, 16), (64, 32))]),
    ("bend45", "bend45", "static", TIP_UZ, elements(16, (16, 32, 64))),
    ("right-angle-dt", "right-angle", "run", PEAK_UZ,
     [(f"dt {dt} s", [("dt_s = 0.05", f"dt_s = {dt}")]) for dt in (0.05, 0.025, 0.0125)]),
    ("right-angle-mesh", "right-angle", "run", PEAK_UZ,
     [(f"2 x {n} elements", [("elements = 10", f"elements = {n}")]) for n in (10, 20, 40)]),
    ("rect-ar8-chord", "rect-ar8", "static", CL,
     panels("chordwise_panels", 8, (8, 16, 32), lambda n: f"{n} x 32 panels")),
    ("rect-ar8-span", "rect-ar8", "static", CL,
     panels("spanwise_panels", 32, (32, 64, 128), lambda n: f"8 x {n} panels")),
    ("rect-ar6-naca0012-chord", "rect-ar6-naca0012", "static", CL_STALL,
     panels("chordwise_panels", 8, (8, 16, 32), lambda n: f"{n} x 24 panels")),
    ("rect-ar6-naca0012-span", "rect-ar6-naca0012", "static", CL_STALL,
     panels("spanwise_panels", 24, (24, 48, 96), lambda n: f"8 x {n} panels")),
    ("hale-trim-span", "hale", "trim", RISE, [
        (f"{a} + {b} elements", [("elements = 16", f"elements = {a}"), ("elements = 8", f"elements = {b}")])
        for a, b in ((16, 8), (32, 16), (64, 32), (128, 64))]),
    ("hale-trim-span-uniform", "hale", "trim", RISE, [
        (f"{a} + {b} uniform elements", [("elements = 16", f"elements = {a}"), ("elements = 8", f"elements = {b}"),
                                          ('spacing = "cosine"', 'spacing = "uniform"')])
        for a, b in ((16, 8), (32, 16), (64, 32), (128, 64))]),
    ("hale-trim-chord", "hale", "trim", RISE,
     panels("chordwise_panels", 4, (4, 8, 16), lambda n: f"{n} chordwise panels")),
    ("goland-flutter-span", "goland-flutter", "flutter", FLUTTER, elements(16, (8, 16, 32))),
    ("goland-flutter-chord", "goland-flutter", "flutter", FLUTTER,
     panels("chordwise_panels", 16, (8, 16, 32), lambda n: f"16 x {n} panels")),
    ("goland-flutter-wake", "goland-flutter", "flutter", FLUTTER,
     [(f"wake {w} chords", [("wake_chords = 20.0", f"wake_chords = {w}")]) for w in (10.0, 20.0, 40.0)]),
    ("goland-rigid-gust-wake", "goland-rigid-gust", "run", ("peak CL", PEAK_CL[1]),
     [("free wake, 8 x 16", gust_mesh(8, 16, wake="free")), ("prescribed wake, 8 x 16", gust_mesh(8, 16))]),
    ("goland-rigid-gust-chord", "goland-rigid-gust", "run", PEAK_CL,
     [(f"{n} x 16, dt = c/{n}", gust_mesh(n, 16)) for n in (8, 16, 32)]),
    ("goland-rigid-gust-span", "goland-rigid-gust", "run", PEAK_CL,
     [(f"8 x {n}, dt = c/8", gust_mesh(8, n)) for n in (8, 16, 32)]),
]


def same(a, b):
    """Whether two case texts are the same case (comments and layout aside)."""
    return a is not None and tomllib.loads(a) == tomllib.loads(b)


NOTES = """
## Reading the table

- The structures (`goland-beam`, `hale-beam`, `bend45`, `right-angle`) and the steady rigid
  wings (`rect-ar8`, `rect-ar6-naca0012`) are within 2 % of their finest rows at the shipped
  mesh; the spanwise panels of the steady wings converge at about first order, so their limits
  lie somewhat below the finest rows (about +1.6 % for `rect-ar8` at its default).
- `goland-rigid-gust`: with one chordwise panel per step the gust peak converges at first order
  (8, 16, 32 panels: +7.3, +3.8, +1.9 % from the Richardson limit 0.003188 of those three), so
  the shipped mesh is now 32 x 16 with the step c/32; 16 spanwise panels are another +1.0 %
  (against 64, at 8 chordwise). A free and a prescribed wake give the same peak to 6 digits
  (the gust is a 1e-3 perturbation of a wing at zero lift), so the example uses the prescribed
  wake. Refining the step alone at 8 chordwise panels raises the peak (to 0.00365 at c/64), and
  with two panels per step the peak stays at 0.00305-0.00307 from 16 to 64 chordwise panels,
  4 % below the one-panel-per-step limit: the limit depends on the ratio of the wake panel
  length to the bound panel length, a consistency question of the time discretisation
  (shed-vortex position, dΓ/dt) that is not resolved here.
- `hale`, `hale-gust`, `hale-stall`: refined in the spanwise panels of the trim only; the
  default (24) is 5.9 % above 192 panels and is kept, because four times the spanwise panels
  make the free-wake runs about 16 times slower. Not refined: chordwise panels (4 -> 8 at 192
  spanwise: +0.46 %, `hale_trim_tip_rise_converges_with_panels`), beam elements, the step, the
  wake length.
- Not refined by this script: `goland-gust` (a coupled free-wake gust run) shares the
  8-chordwise, one-panel-per-step lattice of the rigid gust case (+7.3 % on the rigid peak);
  `goland-flutter` has its own mesh study in docs/validation.md (16 x 16 panels, shipped:
  166.4 m/s, within 1 % of 32 x 16); `hale-flutter` and `hale-turbulence` are not studied.
"""


def run(nansi, command, text, tag):
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, tag + ".toml")
    with open(path, "w") as f:
        f.write(text)
    args = [nansi, command, path, "--json"]
    if command == "run":
        args += ["--out", os.path.join(OUT, tag), "--overwrite", "--quiet"]
    t0 = time.time()
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{tag}: {p.stderr.strip()}")
    return json.loads(p.stdout), time.time() - t0


def main():
    nansi = sys.argv[1]
    wanted = sys.argv[2:] or [s[0] for s in STUDIES]
    cache = json.load(open(CACHE)) if os.path.exists(CACHE) else {}
    for study, name, command, (_, headline), variants in STUDIES:
        if study not in wanted:
            continue
        rows = []
        for i, (label, edits) in enumerate(variants):
            text = edited(example(name), edits)
            old = next((r for r in cache.get(study, []) if same(r.get("case"), text)), None)
            if old is None:
                j, wall = run(nansi, command, text, f"{study}-{i}")
                old = {"value": headline(j), "wall_s": round(wall, 1), "case": text}
            rows.append({**old, "variant": label})
            print(f"{study}: {label}: {old['value']:.6g} ({old['wall_s']} s)", flush=True)
            # Reread: another invocation may have added its studies meanwhile.
            cache = json.load(open(CACHE)) if os.path.exists(CACHE) else {}
            done = [r["case"] for r in rows]
            rest = [r for r in cache.get(study, []) if not any(same(r.get("case"), d) for d in done)]
            cache[study] = rows + rest
            with open(CACHE, "w") as f:
                json.dump(cache, f, indent=1)
        cache[study] = rows
        with open(CACHE, "w") as f:
            json.dump(cache, f, indent=1)
    write_table(cache)


def write_table(cache):
    lines = [
        "# Convergence of the shipped examples",
        "",
        "Generated by `scripts/convergence.sh` (do not edit): each example's headline number at",
        "its shipped mesh and step (marked \"shipped\") and refined, one parameter at a time; the",
        "difference is to the last row of the study (the finest). Wall times on the project's",
        "2-core machine shared with five other jobs, so only indicative.",
        "",
        "| study | example | headline | variant | value | vs finest | wall [s] |",
        "|---|---|---|---|---:|---:|---:|",
    ]
    for study, name, _, (label, _), _ in STUDIES:
        rows = cache.get(study)
        if not rows:
            continue
        ref = rows[-1]["value"]
        for r in rows:
            if same(r.get("case"), example(name)):
                r = {**r, "variant": r["variant"] + " (shipped)"}
            diff = (r["value"] - ref) / abs(ref) * 100.0 if ref else float("nan")
            lines.append(
                f"| {study} | `{name}` | {label} | {r['variant']} | {r['value']:.6g} | "
                f"{diff:+.2f} % | {r['wall_s']} |"
            )
    lines += ["", NOTES.strip(), ""]
    with open(os.path.join(ROOT, "docs", "convergence.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
