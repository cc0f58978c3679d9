# MuJoCo Studio's browser client draws a batch of worlds, with or without a display (docs/viewer.md; schema:
# isaacgym_envs/config/viewer.py ViewerConfig). The GL window of headless=False does not open.
kind: web
host: 127.0.0.1  # this machine only: from another one, ssh -L 8080:localhost:8080 <this host>; 0.0.0.0: every interface
port: 8080       # 0: the first free port from 8080
worlds: 4        # worlds 0..worlds-1 shown at first; the page's Batch panel selects others
fps: 10          # training: state updates sent per second (the step pays a copy of the shown worlds then),
                 # and the page's UI frames per second (playback: every control step, Studio's 60 frames)
realtime: true   # playback (test=True): every control step is sent, held to the task's dt
