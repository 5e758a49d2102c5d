name: x
uav: {vmax: 3}
