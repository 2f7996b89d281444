# breaks: a list at the top level
# expect-key: 
# expect: expected a mapping at the top level, got list
- balloon
- site
