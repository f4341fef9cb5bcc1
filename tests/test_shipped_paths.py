"""`shipped.other_checkout`: a suite read from a checkout other than the imported vts_rl's is told apart
(`vts-rl benchmark` warns: its report would carry the imported code's key)."""

from pathlib import Path

from vts_rl.shipped import PACKAGE_DIR, other_checkout


def fake_checkout(root: Path) -> Path:
    (root / "vts_rl").mkdir(parents=True)
    (root / "vts_rl" / "__init__.py").write_text("")
    (root / "pyproject.toml").write_text("")
    suite = root / "configs" / "benchmark_suite.yaml"
    suite.parent.mkdir()
    suite.write_text("")
    return suite


def test_a_suite_in_another_checkout_names_that_checkout(tmp_path):
    assert other_checkout(fake_checkout(tmp_path / "clone")) == (tmp_path / "clone").resolve()


def test_a_suite_in_the_imported_checkout_or_in_no_checkout_is_not_flagged(tmp_path):
    (tmp_path / "suite.yaml").write_text("")
    assert other_checkout(tmp_path / "suite.yaml") is None
    assert other_checkout(PACKAGE_DIR / "__init__.py") is None  # the imported package's own tree
