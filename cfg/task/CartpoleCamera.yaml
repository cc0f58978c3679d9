# CartpoleCamera: Cartpole from a 64x64 RGB camera (schema: isaacgym_envs/tasks/cartpole_camera.py; docs/cameras.md).
name: CartpoleCamera
env:
  numEnvs: 1024
  numActions: 1
  episodeLength: 500
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  resetDist: 3.0
  maxPoleAngle: 1.5707963267948966   # pi / 2
  failureReward: -2.0
  poleAngleWeight: 1.0
  cartVelocityWeight: 0.01
  poleVelocityWeight: 0.005
  resetPositionNoise: 0.2
  resetVelocityNoise: 0.5
  cameras:
    - name: front            # the MJCF camera in assets/cartpole_camera.xml
      width: 64
      height: 64
      modalities: [rgb]      # rgb, depth, segmentation
      dtype: uint8           # rl_games divides uint8 images by 255
      frames: 2              # the policy sees the last 2 images stacked (6 channels): motion is visible
  observations: [front/rgb]  # the image alone; [front/rgb, state] adds the cart's position and velocity
sim:
  dt: 0.0166
  substeps: 2
  use_graph: true
  capture_step: true
  capture_render: true
  whole_step_graph: false
  compile_step: false
  deterministic: false
  nconmax: null
  njmax: null
  max_unstable_fraction: 0.01
  max_qvel: 1000.0           # rad/s or m/s: a faster dof has blown up (reset as a NaN world is)
randomize: false             # true (or top-level randomize=True): apply `randomization` below: appearance only
randomization:               # schema: isaacgym_envs/config/randomization.py (docs/randomization.md)
  physics:                   # Cartpole's physics stays nominal: each default entry switched off
    friction: {enabled: false}       # override
    mass: {enabled: false}           # override
    com: {enabled: false}            # override
    damping: {enabled: false}        # override
    armature: {enabled: false}       # override
    actuator_gain: {enabled: false}  # override
    gravity: {enabled: false}        # override
    restitution: {enabled: false}
  push: {enabled: false}     # override
  action_noise_std: 0.0      # override
  action_latency: 0          # override
  visual:                    # per world, drawn on reset, in the batched renderer's model (docs/randomization.md)
    enabled: true            # override
    geoms: []                # empty: every geom
    color: {enabled: true, range: [-0.2, 0.2], operation: additive}              # each RGB channel, clamped to [0, 1]
    light_intensity: {enabled: true, range: [0.5, 1.5], operation: scaling}      # the <light>'s colours x factor
    light_direction: {enabled: true, range: [-20.0, 20.0], operation: additive}  # degrees, rotation vector per axis
    light_position: {enabled: true, range: [-0.5, 0.5], operation: additive}     # m, each axis
    textures: {enabled: false}  # the model has no textured material
terrain:                     # the ground: flat only (this model has no floor for task.terrain to replace; docs/terrain.md)
  type: flat
