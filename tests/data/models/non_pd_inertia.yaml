# A model over non_pd_inertia.urdf (problems/model_non_pd_inertia.yaml).
urdf: non_pd_inertia.urdf
base_link: base_link
tip_link: bad_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
