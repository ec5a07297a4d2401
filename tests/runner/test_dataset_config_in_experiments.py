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


def test_the_real_experiment_plans_each_method_where_it_can_run(tmp_path: Path, monkeypatch) -> None:
    """configs/experiments/real.yaml (make table-real): the sensor-depth RoMeO only on the
    TUM-RGBD entries, DVO's released trajectory only on fr1/rpy (read from the shared data,
    the root's variable expanded when it runs), EuRoC with its converted ground truth;
    planning reads no data."""
    from romeo_harness.run.experiment import load_experiment

    monkeypatch.setenv("HARNESS_SHARED_DATA", str(tmp_path / "shared"))
    conf, path = load_experiment(Path(__file__).parents[2] / "configs/experiments/real.yaml",
                                 [f"out={tmp_path / 'store'}"])
    jobs = plan(conf, path, provenance={})
    by_tag: dict[str, list[str]] = {}
    for job in jobs:
        by_tag.setdefault(job.key.tag, []).append(f"{job.key.dataset}/{job.key.sequence}")
        assert job.root.startswith(str(tmp_path / "shared")) and job.dataset_options["stride"] == 1
    tum = ["tum_rgbd/rgbd_dataset_freiburg3_teddy", "tum_rgbd/rgbd_dataset_freiburg1_rpy"]
    assert by_tag["romeo_vo_sensor"] == by_tag["romeo_vo_sensor_always"] == tum
    assert by_tag["romeo_vo_sensor_always_uniform"] == by_tag["romeo_vo_sensor_paper_lambda"] == tum
    assert len(by_tag["droid_vo_xfeat"]) == len(by_tag["constant_velocity"]) == 4 and len(jobs) == 21
    assert by_tag["dvo_rgbd_published"] == ["tum_rgbd/rgbd_dataset_freiburg1_rpy"]
    dvo = next(j for j in jobs if j.key.tag == "dvo_rgbd_published")
    assert (dvo.method, dvo.conf["sensor"]) == ("precomputed", "rgbd")
    assert dvo.conf["root"] == "${HARNESS_SHARED_DATA}/real/tum_rgbd/estimates/jmstark_gpu_odometry"
    euroc = next(j for j in jobs if j.key.dataset == "euroc")
    assert euroc.dataset_options["groundtruth"] == "../estimates/evo_pr746/V101_gt.txt"
