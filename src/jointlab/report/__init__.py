"""The report: experiments registry, HTML and `jointlab reproduce`."""
