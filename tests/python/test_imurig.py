"""Tests of the `imurig` Python module (python/): it must give what the `rig` commands give on
the same input, bit for bit. Run by ctest (tests/CMakeLists.txt) with the system python3, the
module's build folder on PYTHONPATH and IMURIG_RIG_EXE naming the `rig` of the same build."""

import csv
import json
import lzma
import math
import os
import subprocess
import tempfile
import unittest

try:
    import numpy as np
except ImportError as error:  # a missing dependency fails the test, never skips it
    raise SystemExit("numpy is missing: install Debian's python3-numpy (scripts/setup.sh)") from error
try:
    import imurig
except ImportError as error:
    raise SystemExit(
        "the imurig module was not built or is not on PYTHONPATH: install pybind11-dev and "
        "python3-dev (scripts/setup.sh), then reconfigure the build (python/CMakeLists.txt): "
        + str(error)) from error

RIG = os.environ["IMURIG_RIG_EXE"]
BROAD = os.path.join(os.path.dirname(__file__), "..", "data", "broad")


def rig(*args):
    """Runs the `rig` of this build; returns its stdout, failing the test on a non-zero exit."""
    done = subprocess.run([RIG, *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL)
    if done.returncode != 0:
        raise AssertionError(f"rig {' '.join(map(str, args))} exited {done.returncode}:\n"
                             f"{done.stdout}\n{done.stderr}")
    return done.stdout


def read_samples_csv(path):
    """The streams of a samples CSV (t_s,gx,gy,gz,ax,ay,az,mx,my,mz; empty fields where a sensor
    has no sample at that time), parsed with Python's float (correctly rounded, as from_chars)."""
    streams = {"gyr": ([], []), "acc": ([], []), "mag": ([], [])}
    with open(path, newline="") as f:
        rows = csv.reader(f)
        next(rows)
        for row in rows:
            t = float(row[0])
            for name, first in (("gyr", 1), ("acc", 4), ("mag", 7)):
                if len(row) > first and row[first] != "":
                    streams[name][0].append(t)
                    streams[name][1].append([float(v) for v in row[first:first + 3]])
    return {name: (np.array(t, dtype=float), np.array(v, dtype=float).reshape(-1, 3))
            for name, (t, v) in streams.items()}


class Scratch(unittest.TestCase):
    def setUp(self):
        self._dir = tempfile.TemporaryDirectory(prefix="imurig-python-")
        self.dir = self._dir.name

    def tearDown(self):
        self._dir.cleanup()


class ModuleTest(Scratch):
    def test_version_is_the_programs(self):
        first_line = rig("--version").splitlines()[0]
        self.assertEqual(first_line.split()[1], imurig.__version__)

    def test_every_estimator_is_listed_with_its_parameters(self):
        names = imurig.estimator_names()
        self.assertIn("pcf", names)
        self.assertIn("eskf", names)
        params = imurig.describe_params("eskf", {"acc_sigma": "0.5"})
        self.assertEqual(params["acc_sigma"][0], "0.5")
        with self.assertRaises(ValueError):
            imurig.describe_params("no-such-filter")

    def test_a_known_constant_error_splits_into_heading_and_inclination(self):
        # Truth: identity. Estimate: 10° about world z (pure heading), then 10° about x.
        half = math.radians(10.0) / 2
        q_true = np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0]])
        q_est = np.array([[math.cos(half), 0, 0, math.sin(half)],
                          [math.cos(half), math.sin(half), 0, 0]])
        e = imurig.error_angles(q_true, q_est)
        np.testing.assert_allclose(e["heading_deg"], [10.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(e["inclination_deg"], [0.0, 10.0], atol=1e-12)
        np.testing.assert_allclose(e["total_deg"], [10.0, 10.0], atol=1e-12)

    def test_bad_shapes_are_refused_with_the_field_named(self):
        with self.assertRaisesRegex(ValueError, "acc"):
            imurig.run_estimator("pcf", np.zeros(3), np.zeros((3, 3)), np.zeros(3),
                                 np.zeros((2, 3)))


class EstimateTest(Scratch):
    def test_estimate_equals_rig_estimate_bit_for_bit_on_a_real_recording(self):
        # A BROAD trial (tests/data/broad/README.md): hand-held 9-axis IMU, its own clocks.
        record = os.path.join(self.dir, "trial.csv")
        with lzma.open(os.path.join(BROAD, "02_undisturbed_slow_rotation_B.csv.xz")) as f, \
                open(record, "wb") as out:
            out.write(f.read())
        cli_out = os.path.join(self.dir, "q.csv")
        rig("estimate", "--input", record, "--estimator", "rcf", "--output", cli_out)
        with open(cli_out, newline="") as f:
            rows = list(csv.DictReader(f))

        s = read_samples_csv(record)
        py = imurig.estimate("rcf", s["gyr"][0], s["gyr"][1], s["acc"][0], s["acc"][1],
                             s["mag"][0], s["mag"][1])
        self.assertEqual(len(rows), len(py["t_s"]))
        self.assertEqual([float(r["t_s"]) for r in rows], list(py["t_s"]))
        for column, k in (("qw", 0), ("qx", 1), ("qy", 2), ("qz", 3)):
            self.assertEqual([float(r[column]) for r in rows], list(py["q_wb"][:, k]), column)
        self.assertEqual(len(py["calibration"]["b0_world_uT"]), 3)

    def test_unknown_parameters_are_refused_before_any_work(self):
        with self.assertRaisesRegex(ValueError, "no_such_key"):
            imurig.estimate("rcf", np.arange(3) * 0.01, np.zeros((3, 3)), np.arange(3) * 0.01,
                            np.tile([0.0, 0.0, -9.81], (3, 1)), params={"no_such_key": "1"})


class AllanTest(Scratch):
    def test_allan_analysis_equals_rig_allan_bit_for_bit(self):
        record = os.path.join(self.dir, "static.csv")
        rig("simulate", "static", "--hours", "0.02", "--seed", "3", "--out", record)
        out = os.path.join(self.dir, "allan")
        cli_terms = json.loads(rig("allan", "--input", record, "--out", out, "--no-plots",
                                   "--format", "json"))
        s = read_samples_csv(record)
        py = imurig.allan_analysis(s["gyr"][0], s["gyr"][1], s["acc"][0], s["acc"][1])

        with open(os.path.join(out, "allan_gyro.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        curve = py["gyro"]["x"]["curve"]
        self.assertEqual(len(rows), len(curve["tau_s"]))
        self.assertEqual([float(r["tau_s"]) for r in rows], list(curve["tau_s"]))
        for axis in "xyz":
            self.assertEqual([float(r["g" + axis]) for r in rows],
                             list(py["gyro"][axis]["curve"]["adev"]))

        sensors = {"gyro": "gyro", "accelerometer": "acc"}
        for term in cli_terms:
            sensor = "gyro" if term["sensor"] == "gyro" else "accelerometer"
            axis = term["axis"][-1]
            mine = py[sensor][axis]["terms"][term["term"]]
            self.assertEqual(mine["status"], term["status"], term)
            self.assertEqual(mine["value"], term["value_si"], term)
        self.assertTrue(set(sensors) <= set(py))


class DatabaseTest(Scratch):
    def test_a_campaigns_results_read_back_as_rig_query_prints_them(self):
        db = os.path.join(self.dir, "results.sqlite")
        rig("run", "smoke", "--sim", "--db", db, "--seed", "7")
        cli = [json.loads(line) for line in
               rig("query", "results", "--db", db, "--format", "jsonl").splitlines()]
        self.assertTrue(cli)

        store = imurig.Database(db)
        campaigns = store.campaigns()
        self.assertEqual(len(campaigns), 1)
        self.assertEqual(campaigns[0]["name"], "smoke")
        self.assertEqual(campaigns[0]["program_version"].split()[1], imurig.__version__)
        runs = store.runs(campaigns[0]["id"])
        self.assertEqual([r["name"] for r in runs], sorted({row["name"] for row in cli}))
        analyses = {a["id"]: a for r in runs for a in store.analyses(r["id"])}
        # Every row rig query prints is an analysis here, with the same numbers, bit for bit.
        for row in cli:
            mine = analyses[row["analysis"]]
            self.assertEqual((mine["estimator"], mine["init"]), (row["estimator"], row["init"]))
            for column, metric in (("q_rmse_w", "q_rmse_w"), ("q_rmse_z", "q_rmse_z"),
                                   ("heading_motion_deg", "heading_error_motion_rmse_deg"),
                                   ("inclination_motion_deg",
                                    "inclination_error_motion_rmse_deg")):
                self.assertEqual(mine["metrics"][metric], row[column], (row, metric))

        recording = store.recording(runs[0]["id"])
        self.assertGreater(len(recording["gyr_t_s"]), 100)
        self.assertEqual(recording["gyr"].shape[1], 3)
        truth = store.truth(runs[0]["id"])
        self.assertEqual(truth["q_wb"].shape[1], 4)

        # A re-analysis that keeps its per-sample estimates: one per gyro sample, unit quaternions.
        rig("analyze", "--db", db, "--estimator", "pcf", "--init", "aligned", "--store-estimates",
            runs[0]["run_number"])
        store = imurig.Database(db)
        kept = [a for a in store.analyses(runs[0]["id"]) if a["has_estimates"]]
        self.assertEqual([(a["estimator"], a["init"]) for a in kept], [("pcf", "aligned")])
        est = store.estimates(kept[0]["id"])
        self.assertEqual(len(est["t_s"]), len(recording["gyr_t_s"]))
        np.testing.assert_array_equal(est["t_s"], recording["gyr_t_s"])
        np.testing.assert_allclose(np.linalg.norm(est["q_wb"], axis=1), 1.0, atol=1e-9)
        # The stored series is the one whose error the analysis reports.
        err = imurig.error_angles(truth["q_wb"], est["q_wb"])
        rms = math.sqrt(float(np.mean(err["total_deg"] ** 2)))
        self.assertAlmostEqual(rms, kept[0]["metrics"]["total_error_rmse_deg"], places=9)

        with self.assertRaises(KeyError):
            store.runs(12345)


if __name__ == "__main__":
    unittest.main(verbosity=2)
