# Recipe of the embedded default model (ngc_ros/resources/default_model.pt):
#   train --config params/train_default.yaml --data-dir ../shared/data/cmu_li
# Real CMU motion capture (the train split of Li et al.'s CMU benchmark, 7 actions)
# at its true 120 Hz through forward kinematics onto the NTU/Kinect-v2 25-joint
# layout, metres, body frame, 25 fps, plus the same motion as a 30 Hz tracker with
# noise would deliver it, slowed down, and held still ('still' class). Held out:
# one training file per action (validation), the test split and the real clips
# of ../shared/data/cmu (scored by `evaluate --dataset cmu-li-positions`).
# Architecture and loss weight are the paper's; the schedule is cut for 2 CPU cores.
data: cmu-li-positions
out: runs/default
export: ngc_ros/resources/default_model.pt
storage: float16        # float16 weights: the file stays under 16 MB
seed: 0
torch_threads: 1          # training: torch CPU threads (not the node's deprecated parameter)
tau: 10                 # 400 ms observed
horizon: 10             # 400 ms predicted (1000 ms: 2.5x the decoder steps, see README)
window_stride: 2
loss_lambda: 0.4        # eq. 18, the paper's value
huber_delta: 0.01       # in normalised units (~3 mm): L1-like, robust to tracker noise
displacement_scale: 0   # 0 = measure the RMS frame displacement on the training data
teacher_forcing_start: 0.0   # free-running decoder in training, as at inference
linear_skip: true       # a learned linear filter of the window added to each frame (README)
baseline_gate: true     # per window and step: decoder / window mean / constant velocity
acceleration_expert: true  # ... / constant acceleration: the gate sets its damping (README)
epochs: 8
select_by: val_total    # export the epoch of lowest eq. 18 joint loss (prediction + lambda x
                        # recognition) on the validation files: epoch 6 of 8 here
keep_epochs: true       # every epoch kept as runs/default/epoch_NNN.pt, to compare afterwards
lr_step_epochs: 10      # the paper's x0.1 every 10 epochs
