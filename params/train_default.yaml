# Recipe of the embedded default model (ngc_ros/resources/default_model.pt), stage 1:
#   train --config params/train_default.yaml --data-dir ../shared/data
# the jointly trained network (runs/default/export.pt). Stage 2 retrains its recognition
# branch on the locomotion labels with these settings and flags; both stages, resumable:
#   scripts/train_default_model.sh ../shared/data
# Real people: Human3.6M subjects 1, 6, 7, 8, 9 (S11 validates; S5, the test subject, is
# never read) and the train split of Li et al.'s CMU files, through forward kinematics
# onto the NTU/Kinect-v2 25-joint layout with Kinect-like trunk points and a body of its
# own per performer, metres, body frame, 25 fps; seen clean, through trackers drawn around
# the measured Kinect v2 (docs/tracker_realism.md) and held still; CMU also through the
# 1 cm white-noise tracker and slowed down. Labels: the controller taxonomy
# (ngc_ros/data/taxonomy.py). Held out: S11 and one CMU training file per action
# (validation, the choice of the epoch), S5, the CMU test split, the real clips of
# ../shared/data/cmu and the real sensor recordings (scored by `evaluate`).
# Architecture and loss weight are the paper's; the schedule is cut for 2 CPU cores.
data: h36m-cmu-positions
out: runs/default
export: runs/default/export.pt   # stage 2 writes ngc_ros/resources/default_model.pt
storage: float16        # float16 weights: the file stays under 16 MB
seed: 4
torch_threads: 2          # training: torch CPU threads (both cores of this machine)
tau: 10                 # 400 ms observed
horizon: 10             # 400 ms predicted (1000 ms: 2.5x the decoder steps, see README)
window_stride: 10       # H3.6M window stride at 25 fps (its takes are long); CMU a third
loss_lambda: 0.4        # eq. 18, the paper's value
huber_delta: 0.01       # in normalised units (~3 mm): L1-like, robust to tracker noise
displacement_scale: 0   # 0 = measure the RMS frame displacement on the training data
teacher_forcing_start: 0.0   # free-running decoder in training, as at inference
linear_skip: true       # a learned linear filter of the window added to each frame (README)
baseline_gate: true     # per window and step: decoder / window mean / constant velocity
acceleration_expert: true  # ... / constant acceleration: the gate sets its damping (README)
epochs: 5
select_by: val_error_near_best_accuracy
                        # export the epoch of lowest mean joint error on the validation
                        # windows among those within 1 point of the best validation
                        # accuracy (the embedded file, seed 4: epoch 5, where val_total,
                        # eq. 18's joint loss, would have taken epoch 3; in two of five
                        # runs of this recipe val_total took epoch 2, chosen by the
                        # classifier's overfitting: docs/runs/default_slowed_walkers/)
keep_epochs: true       # every epoch kept as runs/default/epoch_NNN.pt, to compare afterwards
lr_step_epochs: 10      # the paper's x0.1 every 10 epochs
