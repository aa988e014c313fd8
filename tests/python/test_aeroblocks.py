"""The Python module against the `aeroblocks` command (the second method: same bits, same
messages) and against published numbers (the BACT open-loop flutter speed, 108.66 m/s)."""

import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import aeroblocks

SOURCE = os.environ.get("AEROBLOCKS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("AEROBLOCKS_BINARY", os.path.join(SOURCE, "build", "aeroblocks"))
DIAGRAMS = os.path.join(SOURCE, "diagrams")


def command(*args):
    return subprocess.run([BINARY, *args], capture_output=True, text=True)


class RunTest(unittest.TestCase):
    def test_run_gives_the_commands_bits_with_a_parameter_set(self):
        path = os.path.join(DIAGRAMS, "bact_digital_pi.json")
        d = aeroblocks.load(path)
        d.set("V_factor", 0.9).set("time.stop", 2)
        r = d.run()
        with tempfile.TemporaryDirectory() as tmp:
            csv = os.path.join(tmp, "run.csv")
            p = command("run", path, "--set", "V_factor=0.9", "--set", "time.stop=2", "--out", csv, "--no-plot")
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(csv) as f:
                header = f.readline().strip().split(",")
            expected = np.loadtxt(csv, delimiter=",", skiprows=1)
        self.assertEqual(r.columns, header)
        self.assertEqual(r.data.shape, expected.shape)
        # The CSV holds %.17g, so it reads back to the same doubles.
        self.assertTrue(np.array_equal(r.data, expected))
        self.assertAlmostEqual(r.t[-1], 2.0)
        self.assertIn("theta", r)
        self.assertEqual(r["theta"].shape, (len(r),))

    def test_every_column_has_a_unit_entry(self):
        # Units come from the output ports' declarations (OutputPortDecl::units); no shipped
        # block declares any yet, so the recorded signals have "" and time has "s".
        r = aeroblocks.load(os.path.join(DIAGRAMS, "bact_open_loop.json")).run(**{"time.stop": 0.01})
        self.assertEqual(list(r.units), r.columns)
        self.assertEqual(r.units["t"], "s")

    def test_run_overrides_are_for_that_run_only(self):
        d = aeroblocks.load(os.path.join(DIAGRAMS, "bact_open_loop.json"))
        self.assertEqual(d.parameters["V_factor"], 1.05)
        short = d.run(**{"time.stop": 0.5})
        self.assertAlmostEqual(short.t[-1], 0.5)
        self.assertEqual(d.overrides, {})

    def test_composed_diagram_runs_with_hierarchical_names(self):
        d = aeroblocks.load(os.path.join(DIAGRAMS, "bact_digital_pi_composed.json"))
        ids = [b for b, _ in d.blocks()]
        self.assertIn("sensors.accel_le", ids)
        self.assertIn("loop.pi", ids)
        flat = aeroblocks.load(os.path.join(DIAGRAMS, "bact_digital_pi.json")).run(**{"time.stop": 1})
        self.assertTrue(np.array_equal(d.run(**{"time.stop": 1}).data, flat.data))


class ResultsFileTest(unittest.TestCase):
    @unittest.skipUnless(hasattr(aeroblocks._aeroblocks, "_read_h5"), "built without HDF5")
    def test_an_h5_results_file_reads_back_the_csv_bits_units_and_context(self):
        # The CSV and .meta.json of the same run are the second method.
        path = os.path.join(DIAGRAMS, "bact_open_loop.json")
        with tempfile.TemporaryDirectory() as tmp:
            csv, h5 = os.path.join(tmp, "run.csv"), os.path.join(tmp, "run.h5")
            for out in (csv, h5):
                p = command("run", path, "--set", "V_factor=1.02", "--stop", "0.5", "--out", out, "--no-plot")
                self.assertEqual(p.returncode, 0, p.stderr)
            expected = np.loadtxt(csv, delimiter=",", skiprows=1)
            with open(os.path.join(tmp, "run.meta.json")) as f:
                meta = json.load(f)
            r = aeroblocks.read_h5(h5)
        self.assertTrue(np.array_equal(r.data, expected))
        self.assertEqual(r.columns, [c["name"] for c in meta["columns"]])
        self.assertEqual([r.units[c["name"]] for c in meta["columns"]], [c["unit"] or "" for c in meta["columns"]])
        self.assertEqual(r.context["diagram_fnv1a64"], meta["diagram_fnv1a64"])
        self.assertEqual(r.context["overrides"], meta["overrides"])
        self.assertEqual(r.context["solver"], meta["solver"])
        self.assertTrue(r.context["ok"])


class AnalysisTest(unittest.TestCase):
    def test_linearize_matches_the_command(self):
        path = os.path.join(DIAGRAMS, "bact_open_loop.json")
        lin = aeroblocks.load(path).linearize(about="equilibrium")
        p = command("linearize", path, "--about", "equilibrium")
        self.assertEqual(p.returncode, 0, p.stderr)
        expected = json.loads(p.stdout)
        self.assertEqual(lin["A"].shape, (4, 4))
        self.assertTrue(np.allclose(lin["A"], np.array(expected["A"]), rtol=1e-12, atol=0))
        self.assertEqual(lin["states"], [s["name"] for s in expected["states"]])

    def test_flutter_speed_is_the_papers(self):
        fl = aeroblocks.load(os.path.join(DIAGRAMS, "bact_open_loop.json")).flutter("V", np.arange(100, 116, 0.5))
        self.assertIsNotNone(fl["flutter_value"])
        self.assertAlmostEqual(fl["flutter_value"], 108.66, delta=0.01)
        self.assertEqual(fl["eigenvalues"].shape[1], len(fl["values"]))
        self.assertEqual(fl["g"].shape, fl["eigenvalues"].shape)
        crossing = fl["crossings"][0]
        self.assertEqual(crossing["kind"], "flutter")
        self.assertAlmostEqual(crossing["frequency_hz"], 4.23, delta=0.01)


class ErrorTest(unittest.TestCase):
    def command_message(self, *args):
        p = command(*args)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertTrue(p.stderr.startswith("error: "), p.stderr)
        return p.stderr[len("error: "):].strip()

    def test_a_broken_file_raises_input_error_with_the_commands_message(self):
        with tempfile.TemporaryDirectory() as tmp:
            broken = os.path.join(tmp, "broken.json")
            with open(broken, "w") as f:
                f.write('{"format": "aeroblocks/1",\n "blocks": [}\n')
            with self.assertRaises(aeroblocks.InputError) as caught:
                aeroblocks.load(broken)
            self.assertEqual(str(caught.exception), self.command_message("validate", broken))
        self.assertIn("invalid JSON near line 2", str(caught.exception))
        self.assertIsInstance(caught.exception, ValueError)

    def test_an_unknown_parameter_raises_where_it_is_set(self):
        path = os.path.join(DIAGRAMS, "bact_open_loop.json")
        d = aeroblocks.load(path)
        with self.assertRaises(aeroblocks.InputError) as caught:
            d.set("V_factr", 1.0)
        self.assertEqual(str(caught.exception), self.command_message("validate", path, "--set", "V_factr=1.0"))
        self.assertIn("did you mean 'V_factor'", str(caught.exception))
        self.assertEqual(d.overrides, {})  # refused, nothing kept

    def test_a_bad_block_parameter_names_file_block_and_field(self):
        with open(os.path.join(DIAGRAMS, "bact_open_loop.json")) as f:
            doc = json.load(f)
        doc["blocks"][1]["params"]["V"] = "V_factor*"
        d = aeroblocks.from_json(json.dumps(doc), file=os.path.join(DIAGRAMS, "edited.json"))
        with self.assertRaises(aeroblocks.InputError) as caught:
            d.validate()
        self.assertIn("edited.json: block 'aero': field 'V'", str(caught.exception))

    def test_a_failed_run_raises_run_error(self):
        # x' = 1000 x overflows long before t = 10 s (tests/runtime: the same diagram's failed run).
        doc = {"format": "aeroblocks/1", "time": {"start": 0, "stop": 10}, "output": {"period": 0.01},
               "blocks": [{"id": "plant", "type": "continuous.state_space",
                           "params": {"A": [[1000.0]], "B": [[0.0]], "C": [[1.0]], "x0": [1.0]}},
                          {"id": "zero", "type": "source.constant", "params": {"value": 0.0}}],
               "links": [{"from": "zero.y", "to": "plant.u"}],
               "record": [{"signal": "plant.y", "name": "x"}]}
        with self.assertRaises(aeroblocks.RunError) as caught:
            aeroblocks.from_json(json.dumps(doc)).run()
        self.assertIsInstance(caught.exception, RuntimeError)
        self.assertTrue(str(caught.exception))

if __name__ == "__main__":
    unittest.main()
