import subprocess
import sys

from vts_rl.cli import main


def test_figures_command_writes_pngs(tmp_path):
    assert main(["figures", "--out", str(tmp_path), "--only", "fig3,fig4,fig5,fig6"]) == 0
    for name in ("fig3_power.png", "fig4_setting_power.png", "fig5_frequencies.png",
                 "fig6_stiffness_transition.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_unknown_figure_is_a_one_line_error(capsys, tmp_path):
    assert main(["figures", "--out", str(tmp_path), "--only", "fig9"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "fig9" in err


def test_console_script_is_installed():
    out = subprocess.run([sys.executable, "-m", "vts_rl.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "figures" in out.stdout
