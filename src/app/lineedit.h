/* lineedit.h — the REPL's line editor behind one small interface, as lua.c
 * keeps it behind lua_readline and sqlite3's shell behind shell_readline.
 * One backend is built in (CMake's CAMDYN_LINE_EDITOR): GNU readline
 * (le_readline.c), libedit's readline compatibility (the same file) or plain
 * stdio lines (le_plain.c). None defines a function of the library it uses.
 * Ctrl-C comes from interrupt.c: a backend asks cd_prompt_interrupted()
 * while it waits for keys and then ends the line. */
#ifndef CD_LINEEDIT_H
#define CD_LINEEDIT_H

/* The candidates for completing `word`, with `before` the line up to it: a
 * malloc'ed, NULL-terminated array of malloc'ed strings (NULL: none). */
typedef char **(*cd_le_completer)(const char *before, const char *word);

/* Before the first line: the completer (NULL: none). */
void cd_le_open(cd_le_completer complete);

/* Reads one line after the prompt: a malloc'ed string without its newline,
 * or NULL, at the end of input or when a Ctrl-C cancelled the line
 * (*cancelled is set then). */
char *cd_le_read(const char *prompt, int *cancelled);

/* An entry for the editor's own history (browsing, searching). */
void cd_le_history_add(const char *entry);

/* After the last line: the terminal as it was. */
void cd_le_close(void);

/* The backend and its version, for camdyn -v ("GNU readline 8.2"). */
const char *cd_le_name(void);

#endif
