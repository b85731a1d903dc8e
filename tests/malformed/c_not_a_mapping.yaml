# a list instead of a mapping
# expect: mapping
- name: x
