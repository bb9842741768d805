#set servo.gain=0.5
#set lattice.nodes=[4,4,2]
#set grippers[1].radius=0.03
name: mini
grippers:
  - {name: a, grasp: [-0.1, 0, 0]}
  - {name: b, grasp: [0.1, 0, 0], regrasp: [0.05, 0, 0]}
initial_path: {from: rest, segments: [{duration: 1, grippers: [{translate: [0, 0, 0.01]}]}]}
servo: {region: {kind: sections, of: 5, sections: [2, 4]}}
planner: {mode: targets, targets: [0.5]}
