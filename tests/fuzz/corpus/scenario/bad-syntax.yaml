name: x
uav: {count: 3
