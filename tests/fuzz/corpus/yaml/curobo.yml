robot_cfg:
  kinematics:
    collision_link_names: [palm_link]
    collision_spheres:
      palm_link: [{center: [0, 0, 0], radius: 0.04}, {center: [0, 0, 0.1], radius: -1}]
