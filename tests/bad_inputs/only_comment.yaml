# breaks: a file with only a comment
# expect-key: 
# expect: the file is empty
# nothing here
