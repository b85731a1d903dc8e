# an empty file
# expect: mapping
