# Types WORDS and a TAB into an interactive zsh (under zsh/zpty) with
# raycast's zsh completion on its fpath, and prints what the line became.
#   zsh -f tests/cli/zsh_complete.zsh SHARE_DIR "raycast ren"
zmodload zsh/zpty || exit 1
zpty z zsh -f -i
zpty -w z "PS1='> '; fpath=($1/zsh/site-functions \$fpath); autoload -Uz compinit; compinit -u -D; setopt nobeep"
zpty -w z "print -r READY''READY"
while zpty -r z line; do [[ $line == *READYREADY* ]] && break; done
zpty -w -n z "$2"$'\t'
sleep 1
zpty -w -n z $'\C-e; print -r END\'\'END\n'
out=''
while zpty -r -t z line; do
  out+=$line
  [[ $line == *ENDEND* ]] && break
done
zpty -d z
print -r -- "$out"
