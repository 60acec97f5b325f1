"""`inrmotion data info` and `data preview` on the embedded dataset."""

import matplotlib.image as mpimg
import numpy as np

from inrmotion.cli import main as cli_main
from inrmotion.data import load_dataset


def test_info_lists_every_class_with_counts(capsys):
    assert cli_main(["data", "info"]) == 0
    out = capsys.readouterr().out
    ds = load_dataset()
    assert f"sequences: {len(ds)}" in out and "fps: 30" in out and ds.fingerprint() in out
    for name, count in ds.class_counts().items():
        line = next(l for l in out.splitlines() if l.startswith(name + " "))
        assert int(line.split()[1]) == count
    assert "length histogram" in out and "pybullet" in out


def test_preview_writes_a_contact_sheet(tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert cli_main(["data", "preview", "--out", str(out), "--poses", "4"]) == 0
    img = mpimg.imread(out)
    rows = len(load_dataset().action_names)
    assert img.shape[0] > img.shape[1] and img.shape[0] >= rows * 100  # one row per action
    assert np.unique(img.reshape(-1, img.shape[-1]), axis=0).shape[0] > 10  # something was drawn
    assert not list(tmp_path.glob("tmp*"))  # the atomic write left no temporary file
    capsys.readouterr()
    jpg = tmp_path / "sheet.jpg"
    assert cli_main(["data", "preview", "--out", str(jpg)]) == 2
    err = capsys.readouterr().err
    assert err == f"inrmotion data: error: {jpg}: the contact sheet is written as PNG; give a path ending in .png\n"
    assert not jpg.exists()
