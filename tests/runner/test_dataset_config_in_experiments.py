"""An experiment on a real download applies configs/datasets/<key>.yaml; synthetic runs do not."""

from pathlib import Path

from romeo_harness.run.experiment import DatasetEntry, ExperimentConfig, plan
from tests.helpers_sequences import write_tum_layout


def test_real_dataset_entries_get_the_dataset_yaml(tmp_path: Path) -> None:
    root = tmp_path / "tum"
    write_tum_layout(root, "rgbd_dataset_freiburg1_xyz", n=6)
    conf = ExperimentConfig(
        name="t", methods=("constant_velocity",), out=tmp_path / "out",
        datasets=(DatasetEntry("tum_rgbd", root, ("rgbd_dataset_freiburg1_xyz",), {"stride": 1}),),
    )
    (job,) = plan(conf, provenance={})
    # The YAML's DROID convention (resize 352x256, crop to 320x240) is merged under the
    # entry's own option (stride 1 wins over the YAML's stride 2).
    assert job.dataset_options["resize"] == [352, 256]
    assert job.dataset_options["stride"] == 1


def test_synthetic_suite_entries_keep_their_own_options(tmp_path: Path, tiny_suite, monkeypatch) -> None:
    from romeo_harness.run import experiment

    monkeypatch.setattr(experiment, "dataset_roots", lambda _conf: {"tum_rgbd": tiny_suite["tum_rgbd"]})
    conf = ExperimentConfig(name="t", methods=("constant_velocity",), out=tmp_path / "out",
                            datasets=(DatasetEntry("tum_rgbd"),))
    jobs = plan(conf, provenance={})
    assert jobs and all(job.dataset_options == {} for job in jobs)


def _shared_data(tmp_path: Path, tiny_suite: dict[str, Path]) -> Path:
    """A shared data folder in the layout of ../shared/data: real-sequences/ holds the tiny
    suite's six datasets (the folder names of the shared copy); real/ holds a partial
    fr1/rpy (rgb.txt lists more frames than the copy has images), an EuRoC sequence with
    ground truth and no images, and a TUM folder with ground truth only."""
    import shutil

    shared = tmp_path / "shared"
    folders = {"kitti": "kitti_odometry", "tum_rgbd": "tum_rgbd", "eth3d": "eth3d_slam",
               "euroc": "euroc_mav", "four_seasons": "fourseasons",
               "cambridge": "cambridge_landmarks"}
    for key, folder in folders.items():
        shutil.copytree(tiny_suite[key], shared / "real-sequences" / folder)
    office = next(tiny_suite["tum_rgbd"].glob("rgbd_dataset_*"))
    rpy = shutil.copytree(office, shared / "real/tum_rgbd/rgbd_dataset_freiburg1_rpy")
    last = float((rpy / "rgb.txt").read_text().split()[-2])
    with open(rpy / "rgb.txt", "a") as listing:
        listing.write(f"{last + 1:.6f} rgb/{last + 1:.6f}.png\n")  # listed, not in the copy
    gt_only = shared / "real/tum_rgbd/rgbd_dataset_freiburg1_xyz"
    gt_only.mkdir()
    shutil.copy(rpy / "groundtruth.txt", gt_only)
    euroc = shared / "real/euroc_mav/V1_02_medium/mav0/state_groundtruth_estimate0"
    euroc.mkdir(parents=True)
    shutil.copy(next(tiny_suite["euroc"].glob("*/mav0/state_groundtruth_estimate0/data.csv")), euroc)
    return shared


def test_the_real_experiment_plans_each_method_where_it_can_run(tmp_path: Path, tiny_suite,
                                                               monkeypatch, caplog) -> None:
    """configs/experiments/real.yaml (make table-real) runs every sequence of the shared data
    that has images and ground truth, whatever its name: here the tiny suite in place of
    the shared copy. The sensor-depth RoMeO runs where datasets ship depth (TUM-RGBD,
    ETH3D), DVO's released trajectory only on fr1/rpy, read as far as its images go; a
    folder with ground truth and no images is not run, and the log says why."""
    import logging

    from romeo_harness.run.experiment import load_experiment

    shared = _shared_data(tmp_path, tiny_suite)
    monkeypatch.setenv("HARNESS_SHARED_DATA", str(shared))
    conf, path = load_experiment(Path(__file__).parents[2] / "configs/experiments/real.yaml",
                                 [f"out={tmp_path / 'store'}"])
    with caplog.at_level(logging.WARNING):
        jobs = plan(conf, path, provenance={})
    by_tag: dict[str, list[str]] = {}
    for job in jobs:
        by_tag.setdefault(job.key.tag, []).append(f"{job.key.dataset}/{job.key.sequence}")
        assert job.root.startswith(str(shared)) and job.dataset_options["stride"] == 1
    suite = [f"{key}/{name}" for key, root in tiny_suite.items()
             for name in _names(key, root)]
    everywhere = sorted(suite + ["tum_rgbd/rgbd_dataset_freiburg1_rpy"])
    assert sorted(by_tag["droid_vo"]) == sorted(by_tag["droid_vo_xfeat"]) == everywhere
    assert sorted(by_tag["constant_velocity"]) == everywhere
    with_depth = sorted(s for s in everywhere if s.startswith(("tum_rgbd/", "eth3d/")))
    for tag in ("romeo_vo_sensor", "romeo_vo_sensor_always", "romeo_vo_sensor_always_uniform",
                "romeo_vo_sensor_paper_lambda"):
        assert sorted(by_tag[tag]) == with_depth
    assert by_tag["dvo_rgbd_published"] == ["tum_rgbd/rgbd_dataset_freiburg1_rpy"]
    dvo = next(j for j in jobs if j.key.tag == "dvo_rgbd_published")
    assert (dvo.method, dvo.conf["sensor"]) == ("precomputed", "rgbd")
    assert dvo.conf["root"] == "${HARNESS_SHARED_DATA}/real/tum_rgbd/estimates/jmstark_gpu_odometry"
    assert dvo.dataset_options["missing_images"] == "skip"
    assert not any("V1_02_medium" in s or "freiburg1_xyz" in s for s in sum(by_tag.values(), []))
    assert "V1_02_medium: not run" in caplog.text and "cam0/data.csv" in caplog.text


def _names(key: str, root: Path) -> list[str]:
    from romeo_harness.run.plugins import DATASETS

    return DATASETS.get(key)(root).sequence_names()


def test_sequence_options_apply_to_their_sequence_only(tmp_path: Path, tiny_suite) -> None:
    """EuRoC V1_01_easy's copy reads a converted ground-truth file: the option goes with that
    sequence alone, and a name that is not one of the entry's sequences is an error."""
    import pytest

    from romeo_harness.core.config import ConfigError

    root = tmp_path / "tum"
    write_tum_layout(root, "a", n=6)
    write_tum_layout(root, "b", n=6)
    entry = DatasetEntry("tum_rgbd", root, ("a", "b"), {"stride": 1},
                         sequence_options={"b": {"max_frames": 4}})
    conf = ExperimentConfig(name="t", methods=("constant_velocity",), out=tmp_path / "out",
                            datasets=(entry,))
    jobs = {job.key.sequence: job for job in plan(conf, provenance={})}
    assert "max_frames" not in jobs["a"].dataset_options
    assert jobs["b"].dataset_options["max_frames"] == 4
    assert jobs["a"].config_hash != jobs["b"].config_hash
    wrong = DatasetEntry("tum_rgbd", root, ("a",), sequence_options={"c": {"max_frames": 4}})
    with pytest.raises(ConfigError, match="sequence_options names \\['c'\\]"):
        plan(ExperimentConfig(name="t", methods=("constant_velocity",), out=tmp_path / "o2",
                              datasets=(wrong,)), provenance={})
