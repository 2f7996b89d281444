# breaks: a plain string at the top level
# expect-key: 
# expect: expected a mapping at the top level, got str
just words
