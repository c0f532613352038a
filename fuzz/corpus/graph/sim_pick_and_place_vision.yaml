# Issue 7 in the loop: the simulated pick-and-place (sim_pick_and_place.yaml: NMPC) with the object's
# pose from the on-board camera instead of ground truth (docs/vision.md, "In the loop").
#   plant ground truth (truth_state, object_pose, joint_state) -> camera_synthetic (50 Hz, renders
#   the LEDs of configs/markers/sim_bottle.yaml, arm occlusion) -> led_markers (50 Hz, placed in the
#   world with mocap_ekf's estimate) -> mission.object, in place of plant.object_pose.
#   osprey run configs/graphs/sim_pick_and_place_vision.yaml --out out/sim_pick_and_place_vision
# 50 Hz: every frame's stamp is on the estimator's 4 ms grid, so the vehicle pose that places a
# detection in the world is the estimate at the frame's own instant, not one up to 4 ms older.
osprey: 1
name: sim_pick_and_place_vision
include:
  - file: sim_pick_and_place.yaml
nodes:
  - name: camera
    plugin: camera_synthetic
    rate: 50
    params:
      camera: ../cameras/firefly_640x480_wide.yaml   # 2.5 mm lens: the starts put the object up to 32 deg aside
      markers: ../markers/sim_bottle.yaml
      # Under the arm: 10 cm ahead of and 18 cm below the base link origin, pitched 5 degrees up.
      # The arm's shoulder is 10 cm below the origin and the arm reaches forward at about that
      # height, so a camera above or beside it looks along it and loses two or three LEDs behind
      # it. From here it sees the LEDs from the start (1.2-2 m out, the object up to 32 degrees
      # aside) to the grasp (tip 0.5 m ahead, 0.1 m below the base: the LEDs 0 to 25 degrees up);
      # the arm still hides one or two low LEDs while it carries the object, and when the vehicle
      # pitches 7 degrees nose down far out (sweep run 42). (22 cm below sees all six in flight but
      # loses three while carrying.)
      camera_position: [0.10, 0.0, -0.18]
      camera_orientation: [0.5213338, -0.4777144, 0.4777144, -0.5213338]
      model: ../models/quadrotor_arm.yaml   # the arm's links hide LEDs behind them
  - name: vision
    plugin: led_markers
    rate: 50
    params:
      markers: ../markers/sim_bottle.yaml
      camera_position: [0.10, 0.0, -0.18]      # the camera's extrinsics, as above
      camera_orientation: [0.5213338, -0.4777144, 0.4777144, -0.5213338]
      # A short prediction: with two LEDs behind the arm's tip (see above) the tracker predicts,
      # and its velocity estimate of the static object (noise at 1.8 m) drifted the prediction
      # 4.5 cm in the default 0.5 s, past the mission's 3 cm retarget (sweep run 42: a missed
      # first grasp). Lost after 0.2 s, the mission keeps the last estimate (< 2 cm off).
      lost_timeout_s: 0.2
summary:
  vision_frames: vision.frames
  vision_detected: vision.detected
  vision_predicted: vision.predicted
  vision_not_found: vision.not_found
  vision_lost_events: vision.lost_events
  vision_rejected: vision.rejected_measurements
connections:
  - {from: plant.truth_state, to: camera.vehicle_state}
  - {from: plant.object_pose, to: camera.object_pose}
  - {from: plant.joint_state, to: camera.joint_state}
  - {from: camera.frame, to: vision.frame}
  - {from: estimator.state, to: vision.vehicle_state, depth: 8}
  - {from: vision.object_pose, to: mission.object, replace: true}
