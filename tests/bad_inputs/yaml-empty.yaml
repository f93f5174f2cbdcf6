# Malformed: a file with only comments.
# expect: the file is empty | expected a mapping of scenario fields
