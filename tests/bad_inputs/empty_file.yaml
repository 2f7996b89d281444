# breaks: an empty file
# expect-key: 
# expect: the file is empty
