# Malformed: a list at the top level.
# expect: expected a mapping of scenario fields at the top level | got list
- name: bad
- dimension: 2
