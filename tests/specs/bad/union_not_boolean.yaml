# expect: 7:48 part 'root_0' union: expected true or false, got a string "no"
rigc: 1
name: bad
skeleton:
  - name: root
parts:
  - {bone: root, sphere: {radius: 0.1}, union: "no"}
