# The grasp task with N = 100 (dt = 0.03 s): everything else from grasp.yaml. Running costs there
# are weighted per second, so this is the same continuous-time problem on a finer grid.
osprey_problem: 1
include: grasp.yaml
name: grasp_n100
horizon: 100
