# expect: 2:1 the top level must be a mapping
- rigc: 1
- name: bad
