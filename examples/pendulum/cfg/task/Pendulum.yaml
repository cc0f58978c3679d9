# Pendulum swing-up, a task outside the package (schema: examples/pendulum/pendulum.py PendulumTaskConfig).
class: examples.pendulum.pendulum:Pendulum   # "module:Class": imported from PYTHONPATH or the current directory
name: Pendulum
env:
  numEnvs: 256
  numActions: 1
  episodeLength: 200
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  angleWeight: 1.0
  velocityWeight: 0.1
  effortWeight: 0.001
  resetVelocityNoise: 1.0
sim:
  dt: 0.0166
  substeps: 2
