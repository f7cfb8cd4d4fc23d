# expect: 3:7 python/object/apply:os.system' is not allowed
rigc: 1
name: !!python/object/apply:os.system ["echo hi"]
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
