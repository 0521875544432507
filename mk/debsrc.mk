# Debian source packages the build compiles itself (issue 18): musl's math (mk/portable_math.mk) and
# SUNDIALS 6.4.1 for the win64 binaries (mk/win64.mk). `apt-get source` runs with a source list,
# package lists and cache kept in build/debsrc/, so the system's apt configuration is untouched.
#   $(DEBSRC)/<name>/.extracted   the unpacked source (Debian patches applied), downloaded once

DEBSRC := build/debsrc
# the key the source list below is signed-by; apt-get source unpacks with dpkg-dev (mk/win64.mk)
APT_PACKAGES += debian-archive-keyring
DEBSRC_SUITE := deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] http://deb.debian.org/debian bookworm main
DEBSRC_APT = -o Dir::Etc::SourceList=$(abspath $(DEBSRC))/sources.list -o Dir::Etc::SourceParts=$(abspath $(DEBSRC))/sources.list.d \
  -o Dir::State::Lists=$(abspath $(DEBSRC))/lists -o Dir::Cache=$(abspath $(DEBSRC))/cache -o Debug::NoLocking=1
# the exact versions (bookworm's): a new Debian revision is a deliberate change here
DEBSRC_VERSION_musl := 1.2.3-1
DEBSRC_VERSION_sundials := 6.4.1+dfsg1-3

$(DEBSRC)/lists/.updated:
	@mkdir -p $(DEBSRC)/lists/partial $(DEBSRC)/cache/archives/partial $(DEBSRC)/sources.list.d
	echo '$(DEBSRC_SUITE)' > $(DEBSRC)/sources.list
	apt-get $(DEBSRC_APT) -qq update
	touch $@

$(DEBSRC)/%/.extracted: $(DEBSRC)/lists/.updated
	rm -rf $(DEBSRC)/$*
	cd $(DEBSRC) && apt-get $(DEBSRC_APT) -qq source --download-only $*=$(DEBSRC_VERSION_$*)
	cd $(DEBSRC) && dpkg-source --no-check -x $*_$(subst 1:,,$(DEBSRC_VERSION_$*)).dsc $* > /dev/null
	touch $@
