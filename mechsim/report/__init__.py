"""Reports: matplotlib figures and Jinja2 templates. Reports present results; they compute nothing new."""
