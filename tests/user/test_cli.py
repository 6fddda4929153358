"""The wavecontrol command and the paper's reproduction."""

import os

import pytest

from wavecontrol import cli, paper


def test_list_names_every_entry(capsys):
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    for name in paper.entries():
        assert name in out


def test_run_one_entry_writes_figure_and_claims(tmp_path, capsys):
    assert cli.main(["run", "delayed_feedback", "--out", str(tmp_path),
                     "--quick"]) == 0
    assert os.path.exists(tmp_path / "delayed_feedback.png")
    out = capsys.readouterr().out
    assert "| delayed_feedback |" in out and "FAILS" not in out


def test_unknown_entry_is_an_error(capsys):
    assert cli.main(["run", "nosuch"]) == 2
    assert "unknown entry 'nosuch'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="wavecontrol list"):
        paper.run("nosuch")


def test_an_output_folder_that_cannot_be_made_is_an_error(tmp_path,
                                                          capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    for cmd in (["run", "delayed_feedback"], ["paper"]):
        assert cli.main(cmd + ["--out", str(blocker / "sub"), "--quick"]) == 2
        err = capsys.readouterr().err
        assert "cannot create the output folder" in err and "--out" in err


def test_version(capsys):
    import wavecontrol
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == \
        f"wavecontrol {wavecontrol.__version__}"


@pytest.mark.slow
def test_paper_reproduces_every_figure_and_every_claim_holds(tmp_path,
                                                            capsys):
    rc = cli.main(["paper", "--out", str(tmp_path), "--quick"])
    out = capsys.readouterr().out
    assert rc == 0, out
    pngs = sorted(p for p in os.listdir(tmp_path) if p.endswith(".png"))
    assert len(pngs) >= len(paper.entries())
    assert "FAILS" not in out


def test_example_script_entry_point(tmp_path, capsys):
    assert paper.example_main("delayed_feedback",
                              ["--out", str(tmp_path), "--quick"]) == 0
    assert "delayed_feedback.png" in capsys.readouterr().out
