name: x
uav:
  radius: -1
allocation: {k: 0}
