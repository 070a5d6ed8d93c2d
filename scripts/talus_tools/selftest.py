"""selftest: checks of talus_tools that need no simulation (standard library only, a few seconds).

- the reference laws against the published test numbers and against their formulas;
- the dam-break data (lengths, ordering) and that every source key has a citation;
- where pages go (docs/ at the defaults, results/pages/ for variants) and the in-place page blocks;
- that every subcommand's --help works and that nothing under scripts/ points outside the tree.

    scripts/talus-tools selftest [-v]
"""
import contextlib
import io
import math
import pathlib
import tempfile
import types
import unittest

from . import common
from . import reference as ref


class Reference(unittest.TestCase):
    def test_lube_at_known_aspect_ratios(self):
        self.assertAlmostEqual(ref.lube_runout(1.0), 1.2)                       # 1.2 a
        self.assertAlmostEqual(ref.lube_runout(0.596), 1.2 * 0.596)
        self.assertAlmostEqual(ref.lube_runout(8.0), 1.9 * 4.0)                 # 1.9 a^(2/3), 8^(2/3) = 4
        self.assertAlmostEqual(ref.lube_runout(27.0), 1.9 * 9.0)
        self.assertAlmostEqual(ref.lube_runout(2.0), max(2.4, 1.9 * 2 ** (2 / 3)))  # transition: the larger fit
        # the values Lube's fits give at Table 1's aspect ratios (3 decimals)
        for a, value in ((1.999, 3.015), (4.762, 5.378), (7.030, 6.973), (9.893, 8.756), (14.833, 11.470)):
            self.assertAlmostEqual(ref.lube_tall(a), value, places=2)
        self.assertAlmostEqual(ref.lube_shallow(1.999), 2.399, places=3)

    def test_slow_release_relation(self):
        table = {29.5: (0.329, 0.880, 1.659, 2.257, 3.204, 4.946), 31: (0.290, 0.824, 1.580, 2.160, 3.080, 4.769),
                 33: (0.241, 0.755, 1.482, 2.040, 2.924, 4.550)}
        for th, row in table.items():
            for a, value in zip((0.5, 1, 2, 3, 5, 10), row):
                self.assertAlmostEqual(ref.slow_release_runout(a, th), value, places=3)
        t = math.tan(math.radians(31))
        self.assertAlmostEqual(ref.slow_release_runout(0.2, 31), 0.2 / (2 * t))  # trapezoid: the top stays
        self.assertAlmostEqual(ref.slow_release_height(3, 31), math.sqrt(6 * t))
        self.assertAlmostEqual(ref.wedge_runout(3.0, 31), ref.slow_release_runout(3.0, 31))

    def test_bagnold_benchmark_numbers(self):
        for case in (ref.BAGNOLD_TEST_LAGREE, ref.BAGNOLD_TEST_GLASS):
            args = (case["angle_rad"], case["mu_s"], case["mu_2"], case["I0"])
            self.assertAlmostEqual(ref.bagnold_inertial_number(*args), case["I"], places=4)
            u = ref.bagnold_velocity(case["h"], case["h"], *args, case["d"], case["g"])
            self.assertAlmostEqual(u, case["u_surface"], delta=1e-3 * case["u_surface"])
            self.assertEqual(ref.bagnold_velocity(0.0, case["h"], *args, case["d"], case["g"]), 0.0)
        c = ref.BAGNOLD_TEST_LAGREE
        m = ref.bagnold_mean_velocity(c["h"], c["angle_rad"], c["mu_s"], c["mu_2"], c["I0"], c["d"], c["g"])
        self.assertAlmostEqual(m, c["u_mean"], places=3)
        with self.assertRaises(ValueError):  # tan θ above μ_2: no steady flow
            ref.bagnold_inertial_number(math.radians(40), 0.38, 0.64, 0.3)

    def test_dam_break_data(self):
        for label, (T, Z, src) in ref.DAM_BREAK_DATA.items():
            self.assertEqual(len(T), len(Z), label)
            self.assertEqual(T, sorted(T), label)
            self.assertEqual(Z, sorted(Z), label)
            self.assertIn(src, ref.CITATIONS)
            for t, z in zip(T, Z):  # the shallow-water front is an upper bound
                self.assertLessEqual(z, ref.ritter_front(t) + 1e-9, label)
        self.assertEqual(ref.ritter_front(1.5), 4.0)
        self.assertAlmostEqual(ref.hydrostatic_pressure(0.0, 0.5, 1000.0), 4905.0)
        self.assertEqual(ref.hydrostatic_pressure(0.6, 0.5, 1000.0), 0.0)

    def test_every_source_is_cited(self):
        keys = [ref.LUBE_SOURCE, ref.SLOW_RELEASE_SOURCE, ref.MARTIN_MOYCE_SOURCE, ref.KOSHIZUKA_OKA_SOURCE,
                ref.RITTER_SOURCE, ref.HE_LIANG_SOURCE, *ref.BAGNOLD_SOURCES,
                *(p["source"] for p in ref.LITERATURE_PARAMETERS)]
        for k in keys:
            self.assertIn(k, ref.CITATIONS)
        for k, text in ref.CITATIONS.items():
            self.assertRegex(text, r"\(\d{4}\)|University", k)  # a year (or, for the seed paper, its institution)
        self.assertIn("Lube", ref.summary_text())

    def test_paper_tables(self):
        self.assertEqual(len(ref.TABLE1), 6)
        for a, h, _ in ref.TABLE1:  # as printed: h_i / d_i within 1.5% of a (a = 4.762 has h_i = 0.4 m)
            self.assertAlmostEqual(h / ref.TABLE1_WIDTH / a, 1.0, delta=0.015)
        for label, parts in ref.TABLE2:
            self.assertAlmostEqual(sum(parts), 3.0, places=3, msg=label)


class Pages(unittest.TestCase):
    def test_write_block_replaces_in_place_and_appends(self):
        with tempfile.TemporaryDirectory() as tmp:
            page = pathlib.Path(tmp) / "p.md"
            common.write_block(page, "validate fig5", ["one"], "Title")
            page.write_text(page.read_text() + "\nhand-written text\n")
            common.write_block(page, "validate fig6", ["six"], "Title")
            common.write_block(page, "validate fig5", ["two", "lines"], "Title")
            text = page.read_text()
            self.assertTrue(text.startswith("# Title\n"))
            self.assertNotIn("one", text)
            self.assertIn("two\nlines", text)
            self.assertLess(text.index("two"), text.index("hand-written text"))  # replaced where it was
            self.assertLess(text.index("hand-written text"), text.index("six"))   # the new block appended
            self.assertEqual(text.count("<!-- talus-tools validate fig5 -->"), 1)

    def test_validate_routes_variants_to_results(self):
        from . import validate as v
        base = dict(scale=None, tag="", models="all", releases="all", page=False)
        args = lambda **k: types.SimpleNamespace(**dict(base, **k))
        v.ARGS, v.EXTRA_SETS = args(), {}
        p = v.Part("fig5", args())
        self.assertTrue(p.committed)
        self.assertEqual(p.figure("fig5_x")[0], common.DOCS / "fig5_x.png")
        self.assertEqual(p.runs.name, "scale0.4")
        self.assertEqual(v.Part("table2", args()).runs.name, "scale0.8")
        for k in (dict(tag="k8"), dict(scale=1.0), dict(models="muI")):
            q = v.Part("fig5", args(**k))
            self.assertFalse(q.committed, k)
            self.assertEqual(q.figure("fig5_x")[0].parent, common.PAGES, k)
        q = v.Part("table2", args(scale=0.8, releases="5,10", tag="k8"))
        self.assertEqual(q.figure("fig7_slow_release_profiles")[1], "fig7_slow_release_profiles_releases5-10_k8.png")
        self.assertEqual(q.runs.name, "scale0.8_k8")
        q = v.Part("fig5", args(scale=1.0, models="muI,MC31", page=True))
        self.assertTrue(q.committed)
        self.assertEqual(q.figure("fig5_runout_vs_aspect_ratio")[1], "fig5_runout_vs_aspect_ratio_scale1.png")
        self.assertEqual(q.block, "validate fig5_scale1_modelsmuI-MC31")
        self.assertTrue(v.Part("table2", args(models="muI")).committed)  # --models concerns fig5 only


    def test_bench_and_table2_resolution_route_their_pages(self):
        from . import bench
        saved = common.DOCS, common.PAGES
        with tempfile.TemporaryDirectory() as tmp:
            common.DOCS, common.PAGES = pathlib.Path(tmp) / "docs", pathlib.Path(tmp) / "pages"
            try:
                args = types.SimpleNamespace(output=None, **bench.COLLAPSE_DEFAULTS)
                with contextlib.redirect_stdout(io.StringIO()):
                    bench.write_page(args, bench.COLLAPSE_DEFAULTS, "collapse", "T", ["table"])
                    args.runs = 5
                    bench.write_page(args, bench.COLLAPSE_DEFAULTS, "collapse", "T", ["other"])
                self.assertIn("<!-- talus-tools bench collapse -->\ntable", (common.DOCS / "performance.md").read_text())
                self.assertEqual(len(list(common.PAGES.glob("benchmarks_collapse_*.md"))), 1)
            finally:
                common.DOCS, common.PAGES = saved


class Convergence(unittest.TestCase):
    def test_observed_order_and_richardson_on_an_exact_sequence(self):
        from .convergence import order_analysis
        for p, c in ((1.0, 0.8), (2.0, -3.0), (1.37, 0.5)):
            levels = [(n, 2.5 + c * n ** -p, 1e-6) for n in (16, 32, 64)]
            o = order_analysis(levels)
            self.assertAlmostEqual(o["p"], p, places=6)
            self.assertAlmostEqual(o["finf"], 2.5, places=6)
            self.assertEqual(o["verdict"], "converging")
            self.assertAlmostEqual(o["finf1" if p == 1.0 else "finf2" if p == 2.0 else "finf"], 2.5, places=6)
            # U is the larger change of f_inf under p -> 1, 2 (the se are negligible here)
            self.assertAlmostEqual(o["U"], max(abs(2.5 - o["finf1"]), abs(2.5 - o["finf2"])), places=5)

    def test_order_is_undefined_when_not_monotone_or_not_significant(self):
        from .convergence import order_analysis
        o = order_analysis([(16, 2.0, 0.01), (32, 2.2, 0.01), (64, 2.1, 0.01)])
        self.assertEqual(o["verdict"], "not monotone")
        self.assertNotEqual(o["p"], o["p"])  # nan
        o = order_analysis([(16, 2.0, 0.01), (32, 2.2, 0.01), (64, 2.21, 0.01)])
        self.assertTrue(o["verdict"].startswith("not significant"), o["verdict"])
        self.assertNotEqual(o["finf"], o["finf"])
        o = order_analysis([(16, 2.0, 0.01), (32, 2.1, 0.01), (64, 2.19, 0.01)])  # shrinking, within the noise
        self.assertTrue(o["verdict"].startswith("differences do not shrink significantly"), o["verdict"])
        self.assertGreater(o["p"], 0)
        self.assertNotEqual(o["finf"], o["finf"])
        o = order_analysis([(16, 2.0, 0.01), (32, 2.1, 0.01), (64, 2.4, 0.01)])
        self.assertLess(o["p"], 0)  # the differences grow: no extrapolation
        self.assertEqual(o["verdict"], "differences grow")
        self.assertNotEqual(o["finf"], o["finf"])

    def test_order_standard_error_matches_a_finite_difference_propagation(self):
        from .convergence import order_analysis
        lv = [(16, 1.90, 0.02), (32, 2.10, 0.03), (64, 2.20, 0.015)]
        o = order_analysis(lv)
        var = 0.0
        for i in range(3):  # numerical derivative of p with respect to each mean, times its se
            h = 1e-7
            up = [list(x) for x in lv]
            up[i][1] += h
            dp = (order_analysis([tuple(x) for x in up])["p"] - o["p"]) / h
            var += (dp * lv[i][2]) ** 2
        self.assertAlmostEqual(o["p_se"], var ** 0.5, places=4)

    def test_convergence_routes_variants_to_results(self):
        from . import convergence as cv
        base = dict(cv.DEFAULTS, page=False)
        study = lambda **k: cv.Study(types.SimpleNamespace(**dict(base, **k)), self.fail)
        s = study()
        self.assertTrue(s.committed)
        self.assertEqual(s.figure("runout"), (common.DOCS / "convergence_runout.png", "convergence_runout.png"))
        self.assertEqual(len(s.cases), 3 * 2 * 3 * 2)
        self.assertEqual(sorted({c.model for c in s.cases}), ["MC31", "muI"])
        for k in (dict(resolutions="16,32,64,128"), dict(seeds=2), dict(models="muI"), dict(table1=True),
                  dict(tag="x", sets=["time.cfl=0.2"])):
            v = study(**k)
            self.assertFalse(v.committed, k)
            self.assertEqual(v.figure("error")[0].parent, common.PAGES, k)
        v = study(resolutions="16,32,64,128", page=True)
        self.assertTrue(v.committed)
        self.assertEqual(v.figure("error")[1], "convergence_res16-32-64-128_error.png")
        flagship = next(c for c in s.cases if c.model == "muI" and c.n == 64 and c.f == 1 and c.k == 0).sets()
        self.assertEqual(flagship["scene.resolution"], 64)  # the flagship as it is: no height, time step, seed
        self.assertFalse({"scene.column.height", "time.dt_max", "scene.seed", "scene.perturbation"} & set(flagship))
        self.assertEqual(len(study(table1=True).aspects), 6)


class CommandLine(unittest.TestCase):
    def test_every_subcommand_has_help(self):
        from .__main__ import build_parser, subcommand_paths
        paths = subcommand_paths()
        self.assertGreaterEqual(len(paths), 11)
        for path in paths + [[]]:
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf), self.assertRaises(SystemExit) as e:
                build_parser().parse_args(path + ["--help"])
            self.assertEqual(e.exception.code, 0, path)
            self.assertIn("usage:", buf.getvalue(), path)

    def test_nothing_points_outside_the_tree(self):
        needle = "/".join(["..", "shared"])
        for f in common.SCRIPTS.rglob("*"):
            if f.is_file() and f.suffix in ("", ".py", ".sh", ".md") and "__pycache__" not in f.parts:
                self.assertNotIn(needle, f.read_text(errors="replace"), str(f))

    def test_set_options_are_parsed_in_order(self):
        errors = []
        sets = common.parse_sets(["scheme.type=isph_coupled", "scheme.iterations=8"], errors.append)
        self.assertEqual(list(sets.items()), [("scheme.type", "isph_coupled"), ("scheme.iterations", "8")])
        common.parse_sets(["novalue"], errors.append)
        self.assertEqual(len(errors), 1)


def run(verbosity=1):
    suite = unittest.defaultTestLoader.loadTestsFromModule(__import__(__name__, fromlist=["_"]))
    return unittest.TextTestRunner(verbosity=verbosity).run(suite).wasSuccessful()
