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
