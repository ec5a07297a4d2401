# Wrapping an external system (here DPVO's demo.py, which writes a TUM file to
# saved_trajectories/<name>.txt under its working directory with --save_trajectory).
# Check the flags against your DPVO checkout; placeholders: see methods/external.py.
# Needs DPVO, its weights and a GPU: an example, not run by the tests.
method: external
conf:
  command: >-
    bash -c "cd {out_dir} && {python} /opt/DPVO/demo.py --imagedir {frames_dir}
    --calib {calib} --network /opt/DPVO/dpvo.pth --save_trajectory --name run
    && cp saved_trajectories/run.txt {out}"
  format: tum
  images: link
  timeout_s: 3600
