# CartPoleSwingUp (tasks/CartPoleSwingUp.yaml): what differs from config/base.yaml. Not a Gym
# task: alpha from the alpha(|O|) rule; a budget that learns the swing-up in a few minutes
# (docs/task_files.md, "A robot of files").
alpha_ppos: auto
total_steps: 400000
