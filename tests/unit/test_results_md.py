#!/usr/bin/env python3
"""Unit test of deploy/results_md.py (docs/results.md from a study folder).

A synthetic study (every file the generator reads, with rows chosen so that
each figure can be worked out by hand) is turned into a results page; the
test checks the numbers it prints, how it words the study's bar (both when
every scenario meets it and when one does not), that it lists the study's
collision runs, and that it links only the figures the study produced.
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
GENERATOR = os.path.join(HERE, "..", "..", "deploy", "results_md.py")
FIELDS = ["scenario", "variant", "method", "seed", "success", "time_to_roundup_s", "collisions", "switches",
          "path_length_m", "smoothness_rad", "min_clearance_uav_m", "min_clearance_obstacle_m",
          "agreement_rate", "oracle_gap", "wall_s", "failure"]
SCENARIOS = [f"{m}-{o}" for m in ("dispersed", "formation", "group") for o in ("free", "static", "dynamic", "mixed")]


def row(scenario, method, seed, success, time=10.0, collisions=0, variant="default"):
    return {"scenario": scenario, "variant": variant, "method": method, "seed": seed, "success": int(success),
            "time_to_roundup_s": f"{time:.1f}" if success else "", "collisions": collisions, "switches": 0,
            "path_length_m": 100.0, "smoothness_rad": 5.0, "min_clearance_uav_m": 1.0,
            "min_clearance_obstacle_m": 1.0, "agreement_rate": 1.0, "oracle_gap": 0.0, "wall_s": 0.1,
            "failure": "collision: uav 1 hit dynamic obstacle 2 at t=3.0 s" if collisions else ""}


def write_part(study, part, rows):
    d = os.path.join(study, part)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(d, "results.md"), "w") as f:
        f.write(f"# {part}\n\n| scenario | method | runs |\n|---|---|---|\n| {rows[0]['scenario']} | x | 1 |\n")


RADIO_VARIANTS = ("range-inf-loss-20", "range-80", "range-80-loss-20", "range-50", "range-50-loss-20", "range-30",
                  "range-30-loss-20")


def make_radio(study, fails_at_50=None):
    """10 seeds per cell: every run succeeds except, at range-50 for
    hungarian, `fails_at_50` (scenario -> (failures, collision runs)); at
    range-30 hungarian succeeds in the first 4 seeds of each scenario."""
    rows = []
    for v in RADIO_VARIANTS:
        for s in SCENARIOS:
            fails, colls = (fails_at_50 or {}).get(s, (0, 0)) if v == "range-50" else (0, 0)
            for seed in range(1, 11):
                for meth in ("hungarian", "auction"):
                    bad = meth == "hungarian" and (seed <= fails or (v == "range-30" and seed > 4))
                    coll = 1 if bad and v == "range-50" and seed <= colls else 0
                    rows.append(row(s, meth, seed, not bad, collisions=coll, variant=v))
    write_part(study, "radio", rows)


def make_study(study, failing=None):
    """20 seeds: hungarian succeeds everywhere in 10 s except `failing`
    (scenario -> (failures, collision runs among them)); greedy succeeds in
    the first 5 seeds of each scenario in 20 s."""
    main = []
    for s in SCENARIOS:
        fails, colls = (failing or {}).get(s, (0, 0))
        for seed in range(1, 21):
            bad = seed <= fails
            main.append(row(s, "hungarian", seed, not bad, collisions=1 if bad and seed <= colls else 0))
            main.append(row(s, "greedy", seed, seed <= 5, time=20.0))
    write_part(study, "main", main)
    write_part(study, "smoothing", [row(s, "hungarian", 1, True, variant=v)
                                    for s in SCENARIOS if s.startswith("formation") for v in ("raw", "smoothed")])
    write_part(study, "robustness", [row(s, "hungarian", 1, True, variant="speed-0.5") for s in SCENARIOS])


def add_figures(study, scenarios):
    """Stand-in figure files (the generator only copies and links them)."""
    for s in scenarios:
        d = os.path.join(study, "figures", s)
        os.makedirs(d, exist_ok=True)
        for name in ("trajectories", "snapshots"):
            for ext in ("svg", "png"):
                with open(os.path.join(d, f"{name}.{ext}"), "w") as f:
                    f.write(f"{s} {name}\n")
    with open(os.path.join(study, "main", "success.png"), "w") as f:
        f.write("chart\n")


def generate(failing=None, figures=(), docs=None, radio=None):
    """The page, and what the generator printed on stderr (into `docs`, a fresh folder unless given);
    `radio`: the range-50 failures of make_radio, or None for a study without the radio rows."""
    with tempfile.TemporaryDirectory() as tmp:
        study, docs = os.path.join(tmp, "study"), docs or os.path.join(tmp, "docs")
        make_study(study, failing)
        if radio is not None:
            make_radio(study, radio)
        if figures:
            add_figures(study, figures)
        done = subprocess.run([sys.executable, GENERATOR, study, "--docs", docs], check=True, capture_output=True,
                              timeout=60, text=True)
        with open(os.path.join(docs, "results.md")) as f:
            page = f.read()
        for s in figures:
            for name in ("trajectories", "snapshots"):
                for ext in ("svg", "png"):
                    assert os.path.exists(os.path.join(docs, "figures", f"{s}-{name}.{ext}")), (s, name, ext)
        chart = os.path.join(docs, "figures", "success-radio.svg")
        assert os.path.exists(chart) == (radio is not None), chart
        return page, done.stderr


class ResultsPage(unittest.TestCase):
    def test_figures_worked_out_by_hand(self):
        page, _ = generate()
        # 80 of 80 hungarian runs per escape mode; greedy 20 of 80 = 25 %
        # (Wilson 95 %, z = 1.96: centre 0.2615, half-width 0.0934: 16.8-35.5)
        self.assertIn("| dispersed | > 90 % | < 2 % | 100.0 % (95.4–100.0) |", page)
        self.assertIn("25.0 % (16.8–35.5) |", page)
        # hungarian 10 s against greedy 20 s: 50 % faster, as the paper says
        self.assertIn("hungarian 10.0 s, greedy 20.0 s: hungarian is 50 % faster", page)
        self.assertIn("hungarian overall: 240 of 240 runs succeed; 0 runs end in a collision.", page)
        self.assertIn("Seeds 1..20 (20 per cell)", page)

    def test_the_bar_met_everywhere(self):
        page, _ = generate({"dispersed-mixed": (1, 0)})  # 95 %: still met
        self.assertIn("On these seeds it is met in all 12 scenarios (the lowest: dispersed-mixed, 95 %)", page)
        self.assertNotIn("not in .", page)

    def test_the_bar_missed(self):
        page, _ = generate({"group-static": (2, 1), "formation-mixed": (1, 1)})
        self.assertIn("It is met in 10 of 12 scenarios; not in formation-mixed (95 %, 1 run with a collision), "
                      "group-static (90 %, 1 run with a collision).", page)
        self.assertIn("hungarian overall: 237 of 240 runs succeed; 2 runs end in a collision (all with "
                      "obstacles; see below).", page)
        # the study's own collision runs, listed from its rows
        self.assertIn("Runs with a collision in this study: hungarian 2, greedy 0 (hungarian: formation-mixed "
                      "seed 1 (uav 1 hit dynamic obstacle 2 at t=3.0 s); group-static seed 1 (uav 1 hit dynamic "
                      "obstacle 2 at t=3.0 s)).", page)

    def test_figures_linked_only_where_produced(self):
        page, err = generate(figures=["dispersed-free", "group-mixed"])
        self.assertIn("![dispersed-free trajectories](figures/dispersed-free-trajectories.png)", page)
        self.assertIn("![group-mixed snapshots](figures/group-mixed-snapshots.png)", page)
        self.assertIn("![success rate by scenario and method](figures/success-main.png)", page)
        # the other 10 scenarios' figures are missing: said, not linked
        self.assertNotIn("figures/formation-static-trajectories.png", page)
        self.assertIn("*The trajectories figure was not produced: figures/formation-static/trajectories.png is "
                      "missing from the study folder.*", page)
        self.assertEqual(page.count("was not produced"), 20)
        self.assertIn("20 figures missing", err)
        self.assertIn("formation-static-trajectories.png", err)
        # none at all: the chart is not linked either
        bare, _ = generate()
        self.assertNotIn("](figures/", bare)
        self.assertIn("*The success chart was not produced", bare)

    def test_figures_of_an_earlier_study_not_linked(self):
        with tempfile.TemporaryDirectory() as docs:
            generate(figures=["dispersed-free"], docs=docs)
            # a later study without figures, into the same docs folder: the old PNGs stay, unlinked
            page, err = generate(docs=docs)
            self.assertTrue(os.path.exists(os.path.join(docs, "figures", "dispersed-free-trajectories.png")))
            self.assertNotIn("figures/dispersed-free-trajectories.png", page)
            self.assertIn("24 figures missing", err)

    def test_radio_rows_worked_out_by_hand(self):
        page, _ = generate(radio={"dispersed-mixed": (2, 1)})
        # range-30 hungarian: 4 of 10 per scenario, 48 of 120 = 40 % (Wilson 31.7-48.9)
        self.assertIn("- At 30 m hungarian succeeds in 40.0 % (31.7–48.9) of its runs (48 of 120).", page)
        # per escape mode 16 of 40 (Wilson 26.3-55.4)
        self.assertIn("| 30 m | 0 % | hungarian | 40.0 % (26.3–55.4) | 40.0 % (26.3–55.4) | 40.0 % (26.3–55.4) | "
                      "40.0 % (31.7–48.9) | 0 |", page)
        # the unlimited lossless cell is the main rows' (20 seeds, all succeed)
        self.assertIn("| unlimited | 0 % | hungarian | 100.0 % (95.4–100.0) |", page)
        self.assertIn("| unlimited | 20 % | auction | 100.0 % (91.2–100.0) |", page)  # 40 of 40 per mode
        # range-50: dispersed-mixed 8 of 10, one with a collision
        self.assertIn("Met in 11 of 12; not in dispersed-mixed (80 %, 1 run with a collision).", page)
        self.assertIn("| 50 m | 0 % | hungarian | 95.0 % (83.5–98.6) |", page)
        self.assertIn("![success against the comm range](figures/success-radio.svg)", page)

    def test_radio_goal_met_and_rows_missing(self):
        page, _ = generate(radio={"group-free": (1, 0)})  # 90 %: still met
        self.assertIn("Met in all 12 scenarios.", page)
        bare, _ = generate()
        self.assertIn("*The limited-radio rows were not run: radio/results.csv is missing from the study folder.*",
                      bare)


if __name__ == "__main__":
    unittest.main()
