# expect: 7:9 did not find expected ',' or ']' (while parsing a flow sequence started at line 6, column 9)
rigc: 1
name: bad
skeleton:
  - name: root
    at: [0, 1, 0
  - name: spine
