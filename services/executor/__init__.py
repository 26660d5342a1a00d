"""The executor: a MuJoCo mobile manipulator, its world and its primitive actions."""
