# expect: 6:1 tab character
rigc: 1
name: bad
skeleton:
  - name: root
	  at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
