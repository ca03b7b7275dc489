"""``python -m mechsim``"""

from .cli import main

if __name__ == "__main__":
    main(prog_name="mechsim")
